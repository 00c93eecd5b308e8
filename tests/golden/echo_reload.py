#!/usr/bin/env python3
"""summary.json echoes the effective scene, and that echo runs to bit-identical results:
for each scene, `cilium sim SCENE` then `cilium sim ECHO` (ECHO: the first run's
summary["scene"] written to a file) must give the same metrics, statistics but wall time,
and byte-identical CSV files; and the echo of the echo is the echo.

    echo_reload.py CILIUM ROOT
"""
import filecmp
import json
import os
import subprocess
import sys
import tempfile

SCENES = [("scenes/rig.json", ["run.periods=2"]),
          ("scenes/rig-sweep.json", ["run.periods=1", "run.samples_per_period=50"]),
          ("scenes/paper/fig3_ER1e-4_ratio10_tangent.json",
           ["filament.links=10", "run.periods=2", "run.until_periodic=false"]),
          ("scenes/paper/beam-differential.json",
           ["filament.grid=41", "run.periods=2", 'outputs=["tip","envelope","decay_length"]'])]


def strip(d):
    if isinstance(d, dict):
        return {k: strip(v) for k, v in d.items() if k not in ("wall_s", "cpu_s", "ref_wall_s")}
    if isinstance(d, list):
        return [strip(x) for x in d]
    return d


def run(cilium, scene, sets, out):
    cmd = [cilium, "sim", scene, "--out", out]
    for s in sets:
        cmd += ["--set", s]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: exit {p.returncode}: {p.stderr}")
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def main():
    cilium, root = sys.argv[1], sys.argv[2]
    bad = 0
    with tempfile.TemporaryDirectory() as tmp:
        for i, (scene, sets) in enumerate(SCENES):
            a = run(cilium, os.path.join(root, scene), sets, os.path.join(tmp, f"a{i}"))
            echo = os.path.join(tmp, f"echo{i}.json")
            with open(echo, "w") as f:
                json.dump(a["scene"], f, indent=1)
            b = run(cilium, echo, [], os.path.join(tmp, f"b{i}"))
            same = {k: strip(a[k]) == strip(b.get(k)) for k in a if k != "scene"}
            same["scene"] = a["scene"] == b["scene"]
            csvs = [n for n in os.listdir(os.path.join(tmp, f"a{i}")) if n.endswith(".csv")]
            for n in csvs:
                same[n] = filecmp.cmp(os.path.join(tmp, f"a{i}", n),
                                      os.path.join(tmp, f"b{i}", n), shallow=False)
            ok = all(same.values())
            print(f"{scene}: echo reruns {'bit-identically' if ok else 'DIFFERENTLY'} "
                  f"({', '.join(k for k in same if same[k])})")
            if not ok:
                print("  differs:", [k for k in same if not same[k]])
            bad += not ok
    print(f"{len(SCENES) - bad} passed, {bad} failed")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
