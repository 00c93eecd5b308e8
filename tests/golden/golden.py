#!/usr/bin/env python3
"""The regression net: golden values of the paper's figures and the rig, with a digit
tolerance. Each case runs `cilium sim` on a shipped scene (with --set overrides) and compares
the named summary metrics, or the rig's tip path over its last period, with the values
recorded in golden.json. The goldens are a record of this code's answers (checked against the
paper in docs/figures.md when they were recorded), not an independent truth: they catch a
change of answer that nobody meant.

    golden.py CILIUM ROOT           compare (exit 1 naming every value out of tolerance)
    golden.py CILIUM ROOT --update  record the current answers into golden.json
    golden.py CILIUM ROOT --only NAME[,NAME]   run some cases
"""
import csv
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
GOLDEN = os.path.join(HERE, "golden.json")

FIG3 = ["fig3_ER1e-4_ratio1_secant", "fig3_ER1e-4_ratio10_secant", "fig3_ER1e-4_ratio10_tangent",
        "fig3_ER1e-4_ratio1000_secant", "fig3_ER1e-4_ratio1000_tangent",
        "fig3_ER1.6e-3_ratio1_secant", "fig3_ER1.6e-3_ratio10_secant",
        "fig3_ER1.6e-3_ratio10_tangent", "fig3_ER1.6e-3_ratio1000_secant",
        "fig3_ER1.6e-3_ratio1000_tangent"]


def cases():
    out = []
    # Fig. 3 (N = 40, rtol 1e-6): K, K_max, s_max, Fbar / Fbar_sym; the solver's tolerance
    # leaves about 5 digits, so they are compared to 1e-4 relative
    for name in FIG3:
        out.append({"name": name, "scene": f"scenes/paper/{name}.json", "set": [],
                    "metrics": ["K", "K_max", "s_max", "pin_force_ratio", "tip_amplitude"],
                    "rel": 1e-4})
    # the beam's decay length l at E_L/E_R = 1, 2, 5, 10 (tanh-secant, order 4, 81 points,
    # 20 periods from rest: the paper's protocol on a grid the suite can afford)
    for r in (1, 2, 5, 10):
        out.append({"name": f"beam_secant_ratio{r}", "scene": "scenes/paper/beam-differential.json",
                    "set": ["filament.grid=81", f"filament.stiffness.E_L={r * 1e-4:.17g}",
                            "solver.rtol=1e-7", 'outputs=["tip","envelope","decay_length"]'],
                    "metrics": ["decay_length", "decay_length_l2", "tip_amplitude"],
                    "rel": 1e-5})
    # the rig's tip path over its last period (rtol 1e-8): 1e-6 of the filament's length
    out.append({"name": "rig_tip_path", "scene": "scenes/rig.json", "set": ['outputs=["tip"]'],
                "metrics": ["tip_amplitude"], "tip_path": True, "rel": 1e-6, "abs": 6e-8})
    return out


def run(cilium, root, case, tmp):
    out = os.path.join(tmp, case["name"])
    cmd = [cilium, "sim", os.path.join(root, case["scene"]), "--out", out]
    for s in case["set"]:
        cmd += ["--set", s]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"{case['name']}: {' '.join(cmd)} exited {p.returncode}: {p.stderr}")
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    got = {m: summary["metrics"][m] for m in case["metrics"]}
    if case.get("tip_path"):
        with open(os.path.join(out, "tip.csv")) as f:
            rows = [[float(x) for x in r] for r in list(csv.reader(f))[1:]]
        spp = summary["scene"]["run"]["samples_per_period"]
        got["tip_path"] = rows[-(spp + 1):]
    return got


def close(a, b, rel, ab):
    return abs(a - b) <= max(rel * max(abs(a), abs(b)), ab)


def main():
    if len(sys.argv) < 3:
        print(__doc__)
        return 2
    cilium, root = sys.argv[1], sys.argv[2]
    update = "--update" in sys.argv
    only = None
    if "--only" in sys.argv:
        only = set(sys.argv[sys.argv.index("--only") + 1].split(","))
    golden = {}
    if os.path.exists(GOLDEN):
        with open(GOLDEN) as f:
            golden = json.load(f)
    bad = 0
    with tempfile.TemporaryDirectory() as tmp:
        for case in cases():
            if only and case["name"] not in only:
                continue
            got = run(cilium, root, case, tmp)
            if update:
                golden[case["name"]] = got
                print(f"{case['name']}: recorded")
                continue
            want = golden.get(case["name"])
            if want is None:
                print(f"{case['name']}: no golden value (run with --update)")
                bad += 1
                continue
            rel, ab = case["rel"], case.get("abs", 0.0)
            for m in case["metrics"]:
                ok = close(got[m], want[m], rel, ab)
                print(f"{case['name']}: {m} {got[m]:.10g} (golden {want[m]:.10g}) "
                      f"{'ok' if ok else 'DIFFERS'}")
                bad += not ok
            if case.get("tip_path"):
                g, w = got["tip_path"], want["tip_path"]
                worst = 0.0
                ok = len(g) == len(w)
                for rg, rw in zip(g, w):
                    for a, b in zip(rg, rw):
                        ok &= close(a, b, rel, ab)
                        worst = max(worst, abs(a - b))
                print(f"{case['name']}: tip path over the last period, {len(g)} samples, worst "
                      f"difference {worst:.3g} {'ok' if ok else 'DIFFERS'}")
                bad += not ok
    if update:
        with open(GOLDEN, "w") as f:
            json.dump(golden, f, indent=1, sort_keys=True)
            f.write("\n")
        return 0
    print(f"{'golden: all values within tolerance' if not bad else f'golden: {bad} DIFFER'}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
