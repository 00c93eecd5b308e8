#!/usr/bin/env python3
"""test_outputs.py CILIUM WORKDIR: what cilium sim, sweep, bench and mock do at the edges.

- every output kind of cilium sim (N-link and beam), sweep, bench, drive and replay, made a symlink to
  /dev/full: exit 1 and a message naming that file;
- a too-long --out: exit 2; an --out holding an earlier run's files: exit 2 unless --force, and
  with --force nothing of the earlier run is left that this run did not write; summary.json
  lists exactly the files in the directory;
- shape.csv, curvature.csv and every other CSV: one header name per column (Python's csv);
- cilium sweep --metric bogus / --map bogus: exit 2; sweep.csv flags the ill-posed points;
- cilium mock --fault corrupt=99999 and wrong-id=<own id>: exit 2;
- a scene found by name from another directory;
- --max-output: a run that would write more refuses (exit 2) before running;
- SIGINT and SIGTERM: the run stops, every CSV row whole, summary.json with stopped_by signal
  (links, and the beam's spin-up).
"""
import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time

CILIUM, WORK = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
SRC = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
RIG = os.path.join(SRC, "scenes", "rig.json")
BEAM = os.path.join(SRC, "scenes", "paper", "beam-uniform.json")
SECANT = os.path.join(SRC, "scenes", "paper", "fig3_ER1e-4_ratio1000_secant.json")
fails = 0


def check(ok, what):
    global fails
    print("%s: %s" % ("ok" if ok else "FAIL", what))
    fails += not ok


def run(*args, timeout=300, cwd=None):
    p = subprocess.run([CILIUM] + [str(a) for a in args], capture_output=True, text=True,
                       timeout=timeout, cwd=cwd)
    if p.returncode < 0:  # killed by a signal (a sanitizer's abort): show why
        print("note: %s ended by signal %d; its stderr ends:\n%s"
              % (" ".join(str(a) for a in args[:2]), -p.returncode, p.stderr[-3000:]))
    return p.returncode, p.stderr


def fresh(name):
    d = os.path.join(WORK, name)
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    return d


ALL_LINKS = '["tip","shape","curvature","pin_force","energy","K","plots"]'
LINKS_ARGS = ["sim", RIG, "--set", "run.periods=1", "--set", "run.samples_per_period=40",
              "--set", "outputs=" + ALL_LINKS, "--force", "-q"]
BEAM_ARGS = ["sim", BEAM, "--set", "run.periods=1", "--set", "filament.grid=41",
             "--set", 'outputs=["tip","envelope","decay_length","snapshots","plots"]', "--force",
             "-q"]


def devfull(kind, name, args, sub=""):
    """args run with DIR/sub/name a symlink to /dev/full: exit 1 naming it."""
    d = fresh("full_%s_%s" % (kind, name.replace("/", "_")))
    target = os.path.join(d, sub, name)
    os.makedirs(os.path.dirname(target), exist_ok=True)
    os.symlink("/dev/full", target)
    rc, err = run(*(args + ["--out", d]))
    check(rc == 1 and target in err,
          "%s: %s on /dev/full: exit %d, %s" % (kind, name, rc,
                                                "named" if target in err else "not named: " + err))


# ---- every write checked -------------------------------------------------------------------
for name in ["summary.json", "tip.csv", "shape.csv", "curvature.csv", "pin_force.csv",
             "energy.csv", "waveform.png", "kymograph.png"]:
    devfull("sim", name, LINKS_ARGS)
for name in ["summary.json", "tip.csv", "envelope.csv", "snapshots.csv", "beat.png",
             "centred.png"]:
    devfull("sim-beam", name, BEAM_ARGS)
SWEEP_ARGS = ["sweep", RIG, "--set", "run.periods=1", "--set", "run.samples_per_period=20",
              "--set", 'outputs=["tip","K"]', "--grid", "actuation.amplitude=0.5,1",
              "--map", "tip_amplitude", "--threads", "1", "--force", "-q"]
# sweep.csv and point.json are written through a temporary file renamed over them
for name in ["sweep.csv.tmp", "map-tip_amplitude.png", "points/0/point.json.tmp",
             "points/1/tip.csv"]:
    devfull("sweep", name, SWEEP_ARGS)
# the drive (the in-process mock on a virtual clock) and its replay: CSV, log, summary, plots
DRIVE_ARGS = ["drive", "--port", "mock:virtual", RIG, "--periods", "1", "--quiet"]
for name in ["drive.csv", "drive.log", "summary.json", "angle.png", "beat.png", "kymographs.png",
             "pred_measured/waveform.png", "pred_commanded/kymograph.png"]:
    devfull("drive", name, DRIVE_ARGS)
drive_log = os.path.join(fresh("drive_for_replay"), "drive")
rc, _ = run(*(DRIVE_ARGS + ["--out", drive_log]))
check(rc == 0, "drive for the replay: exit %d" % rc)
for name in ["drive.csv", "summary.json", "angle.png", "beat.png", "kymographs.png",
             "pred_measured/kymograph.png"]:
    devfull("replay", name, ["replay", os.path.join(drive_log, "drive.log"), "--quiet"])
cache = os.path.join(WORK, "bench-cache")
for name in ["bench.csv", "bench.json", "wp_rig.png"]:
    devfull("bench", name, ["bench", "all", "--smoke", "--repeats", "1", "--cache", cache])

# ---- --out: too long, stale files, --force, the files list -----------------------------------
long_dir = os.path.join(WORK, "x" * 200, *(["y" * 200] * 20))
for args in (["sim", RIG], ["sweep", RIG, "--grid", "actuation.amplitude=0.5,1"]):
    rc, err = run(*(args + ["--out", long_dir]))
    check(rc == 2 and "--out" in err, "%s: an --out of %d characters: exit %d"
          % (args[0], len(long_dir), rc))

d = fresh("stale")
sim_short = ["sim", RIG, "--set", "run.periods=1", "--set", "run.samples_per_period=20", "-q",
             "--out", d]
rc1, _ = run(*(sim_short + ["--set", "outputs=" + ALL_LINKS, "--force"]))
first = sorted(os.listdir(d))
rc2, err2 = run(*(sim_short + ["--set", 'outputs=["tip"]']))
check(rc1 == 0 and rc2 == 2 and "--force" in err2,
      "sim: an --out holding an earlier run's files: exit %d (first run %d)" % (rc2, rc1))
check(sorted(os.listdir(d)) == first, "sim: the refused run left the directory as it was")
rc3, _ = run(*(sim_short + ["--set", 'outputs=["tip"]', "--force"]))
listed = json.load(open(os.path.join(d, "summary.json")))["files"]
check(rc3 == 0 and sorted(os.listdir(d)) == sorted(listed) == ["summary.json", "tip.csv"],
      "sim --force: only this run's files remain, and summary.json lists them: %s"
      % sorted(os.listdir(d)))
ds = fresh("stale_sweep")
open(os.path.join(ds, "notes.txt"), "w").close()
rc, err = run("sweep", RIG, "--grid", "actuation.amplitude=0.5,1", "--out", ds, "-q")
check(rc == 2 and "--force" in err, "sweep: an --out holding other files: exit %d" % rc)

# ---- CSV: one header name per column -----------------------------------------------------------
d = fresh("csv")
rc, _ = run(*(LINKS_ARGS + ["--out", d]))
db = fresh("csv_beam")
rcb, _ = run(*(BEAM_ARGS + ["--out", db]))
check(rc == 0 and rcb == 0, "CSV runs: exit %d, %d" % (rc, rcb))
for folder in (d, db):
    for name in sorted(os.listdir(folder)):
        if name.endswith(".csv"):
            rows = list(csv.reader(open(os.path.join(folder, name))))
            widths = {len(r) for r in rows[1:]}
            check(len(rows) > 2 and widths == {len(rows[0])} and len(set(rows[0])) == len(rows[0]),
                  "%s: %d distinct header names over rows of %s columns"
                  % (name, len(set(rows[0])), sorted(widths)))

# ---- sweep: metric names, the ill-posed flag ------------------------------------------------
for opt in ("--metric", "--map"):
    rc, err = run("sweep", RIG, "--grid", "actuation.amplitude=0.5,1", opt, "bogus",
                  "--out", fresh("bogus" + opt))
    check(rc == 2 and "bogus" in err, "sweep %s bogus: exit %d" % (opt, rc))
# every metric a summary holds is a name --metric accepts (the sweep's list kept in step)
names = set()
for folder in (os.path.join(WORK, "csv"), os.path.join(WORK, "csv_beam")):
    met = json.load(open(os.path.join(folder, "summary.json")))["metrics"]
    names |= {k for k, v in met.items() if isinstance(v, (int, float, list))}
bad = []
for name in sorted(names):
    rc, err = run("sweep", RIG, "--grid", "actuation.amplitude=0.5,1", "--metric", name,
                  "--max-points", "0", "--out", fresh("metric_name"), "-q")
    if rc != 0:
        bad.append("%s (exit %d)" % (name, rc))
check(len(names) >= 8 and not bad, "sweep --metric accepts the %d metrics the summaries hold%s"
      % (len(names), ": refused " + ", ".join(bad) if bad else ""))
d = fresh("ill")
rc, err = run("sweep", SECANT, "--set", "run.periods=1", "--set", "run.samples_per_period=20",
              "--set", "filament.links=6", "--set", 'outputs=["tip"]',
              "--grid", "filament.stiffness.ratio=2,100", "--out", d, "-q", "--threads", "1")
rows = list(csv.DictReader(open(os.path.join(d, "sweep.csv")))) if rc == 0 else []
check([r.get("ill_posed") for r in rows] == ["0", "1"],
      "sweep.csv ill_posed at E_L/E_R = 2, 100 (tanh-secant): %s"
      % [r.get("ill_posed") for r in rows])

# ---- mock: faults that would inject nothing ------------------------------------------------
for fault in ("corrupt=99999", "wrong-id=1"):
    p = subprocess.run([CILIUM, "mock", "--stdio", "--fault", fault], stdin=subprocess.DEVNULL,
                       capture_output=True, text=True, timeout=10)
    check(p.returncode == 2 and fault.split("=")[0] in p.stderr,
          "mock --fault %s: exit %d" % (fault, p.returncode))

# ---- a scene by name, from elsewhere; the output budget --------------------------------------
d = fresh("byname")
rc, err = run("sim", "rig", "--set", "run.periods=1", "--out", d, "-q", cwd="/")
check(rc == 0 and os.path.exists(os.path.join(d, "summary.json")),
      "cilium sim rig (by name, cwd /): exit %d %s" % (rc, err.strip()))
t0 = time.time()
rc, err = run("sim", RIG, "--set", "run.periods=1e6", "--out", fresh("budget"))
check(rc == 2 and "--max-output" in err and time.time() - t0 < 10,
      "run.periods = 1e6 (about 80 GB of CSV): refused by the output budget, exit %d" % rc)

# ---- solver.disable: every shortcut off gives the same answer; summary.json names the bits --
for scene, names, metric, extra in (
        (RIG, ["uniform_path", "limit_skip", "force_skip", "periodic_stop", "analytic_jacobian",
               "compiled_kernels"], "tip_amplitude", ["--set", "run.periods=1"]),
        (BEAM, ["uniform_path", "periodic_stop", "analytic_jacobian", "compiled_kernels"],
         "decay_length", ["--set", "run.periods=2", "--set", "filament.grid=41"])):
    got = {}
    for tag, sets in (("on", []), ("off", ["--set", "solver.disable=" + json.dumps(names)])):
        d = fresh("disable_%s_%s" % (os.path.basename(scene), tag))
        rc, err = run("sim", scene, *extra, *sets, "--out", d, "-q")
        try:
            got[tag] = json.load(open(os.path.join(d, "summary.json"))) if rc == 0 else {}
        except (OSError, ValueError):
            got[tag] = {}
    on, off = got["on"], got["off"]
    a = on.get("metrics", {}).get(metric)
    b = off.get("metrics", {}).get(metric)
    check(on.get("run", {}).get("disable") == [] and off.get("run", {}).get("disable") == names
          and a is not None and b is not None and abs(a - b) <= 1e-6 * abs(a),
          "%s: solver.disable %s: run.disable echoed, %s %r vs %r"
          % (os.path.basename(scene), names, metric, a, b))

# ---- SIGINT / SIGTERM: whole rows and a summary ---------------------------------------------
for sig, wait in ((signal.SIGINT, 1.5), (signal.SIGTERM, 4.5)):
    d = fresh("signal_%d" % sig)
    quiet = ["-q"] if sig == signal.SIGINT else []  # SIGTERM's run shows its progress
    p = subprocess.Popen([CILIUM, "sim", RIG, "--set", "run.periods=100000", "--set",
                          'outputs=["tip","shape","pin_force","energy"]', "--max-output", "0",
                          "--out", d] + quiet, stderr=subprocess.PIPE, text=True)
    time.sleep(wait)
    p.send_signal(sig)
    try:
        _, err = p.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        p.kill()
        _, err = p.communicate()
    s = {}
    try:
        s = json.load(open(os.path.join(d, "summary.json")))
    except (OSError, ValueError):
        pass
    run_info = s.get("run", {})
    whole = True
    for name in ("tip.csv", "shape.csv", "pin_force.csv", "energy.csv"):
        text = open(os.path.join(d, name)).read()
        rows = list(csv.reader(text.splitlines()))
        whole &= text.endswith("\n") and len(rows) > 2 and {len(r) for r in rows} == {len(rows[0])}
    check(p.returncode == 128 + sig and run_info.get("stopped_by") == "signal" and whole,
          "%s: exit %d, stopped_by %s, every CSV row whole: %s"
          % (signal.Signals(sig).name, p.returncode, run_info.get("stopped_by"), whole))
    if quiet:
        check(err == "", "--quiet: nothing on stderr (%r)" % err[:200])
    else:
        check("ETA" in err and "files in " + d in err,
              "a run past 3 s shows progress with an ETA and where the files went: %r"
              % err[-300:])

# the beam's spin-up stops the same way (a stop request at the next step)
d = fresh("signal_beam")
p = subprocess.Popen([CILIUM, "sim", BEAM, "--set", "run.periods=100000", "--max-output", "0",
                      "--out", d, "-q"], stderr=subprocess.PIPE, text=True)
time.sleep(1.5)
p.send_signal(signal.SIGINT)
try:
    _, err = p.communicate(timeout=30)
except subprocess.TimeoutExpired:
    p.kill()
    _, err = p.communicate()
s = {}
try:
    s = json.load(open(os.path.join(d, "summary.json")))
except (OSError, ValueError):
    pass
text = open(os.path.join(d, "tip.csv")).read() if os.path.exists(os.path.join(d, "tip.csv")) else ""
rows = list(csv.reader(text.splitlines()))
whole = text.endswith("\n") and len(rows) > 2 and {len(r) for r in rows} == {2}
check(p.returncode == 128 + signal.SIGINT and s.get("run", {}).get("stopped_by") == "signal"
      and whole and err == "",
      "beam, SIGINT: exit %d, stopped_by %s, tip.csv rows whole: %s, stderr %r"
      % (p.returncode, s.get("run", {}).get("stopped_by"), whole, err[:200]))

print("%d failure(s)" % fails)
sys.exit(1 if fails else 0)
