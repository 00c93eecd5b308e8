#!/usr/bin/env python3
"""cilium drive with the scene's other drive profiles, against the virtual servo:
- a sweep (scenes/rig-sweep.json, sped up): the commanded angle of every tick is the sweep's
  closed form (constant speed between parabolic turns, computed here independently), the
  shaft follows it, and the run completes;
- a sampled drive cannot go --via firmware (the firmware streams a sine or a sweep): exit 2
  naming actuation.profile, before any port is opened.

    drive_profiles.py CILIUM ROOT
"""
import csv
import json
import math
import os
import subprocess
import sys
import tempfile


def sweep_angle(t, a, b, v, blend):
    """From a to b and back at speed v, parabolic blends of duration `blend` centred on the
    turns; starts at rest at a (mid-blend). Independent of common/profile's code."""
    span = abs(b - a)
    half = span / v + blend / 2.0
    sgn = 1.0 if b > a else -1.0
    k = math.floor(t / half)
    u = t - k * half
    lo, d = (a, sgn) if k % 2 == 0 else (b, -sgn)
    acc = 2.0 * v / blend if blend > 0 else math.inf  # from rest to v in half a blend
    if u < blend / 2:  # leaving the turn at lo
        return lo + d * 0.5 * acc * u * u
    if u > half - blend / 2:  # arriving at the other turn
        w = half - u
        return lo + d * (span - 0.5 * acc * w * w)
    return lo + d * (v * (u - blend / 2) + 0.5 * acc * (blend / 2) ** 2)


def main():
    cilium, root = sys.argv[1], sys.argv[2]
    bad = 0
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "sweep")
        v, blend = 0.5, 0.5
        cmd = [cilium, "drive", "--port", "mock:virtual", os.path.join(root, "scenes/rig-sweep.json"),
               "--set", "run.periods=1", "--set", f"actuation.speed={v}", "--set",
               f"actuation.blend={blend}", "--out", out]
        p = subprocess.run(cmd, capture_output=True, text=True)
        ok = p.returncode == 0
        print(f"sweep drive: exit {p.returncode}")
        if ok:
            rows = list(csv.DictReader(open(os.path.join(out, "drive.csv"))))
            worst = max(abs(float(r["theta_cmd"]) -
                            sweep_angle(float(r["t"]), -math.pi / 2, math.pi / 2, v, blend))
                        for r in rows)
            track = max(abs(float(r["theta_cmd"]) - float(r["theta_meas"])) for r in rows)
            s = json.load(open(os.path.join(out, "summary.json")))
            print(f"  {len(rows)} ticks; commanded angle vs the closed form: worst {worst:.2e} rad; "
                  f"shaft within {math.degrees(track):.2f} deg; rms "
                  f"{s['metrics']['tracking_rms_deg']:.3f} deg")
            ok = worst < 1e-9 and track < math.radians(5) and len(rows) > 1000
        else:
            print(p.stderr)
        bad += not ok
        # a sampled drive --via firmware is refused before anything is opened
        csvf = os.path.join(tmp, "s.csv")
        with open(csvf, "w") as f:
            f.write("t,angle\n0,0\n1,0.5\n2,0\n")
        cmd = [cilium, "drive", "--via", "firmware", "--port", "unix:" + os.path.join(tmp, "none"),
               os.path.join(root, "scenes/rig.json"), "--set",
               'actuation={"profile":"sampled","file":"%s"}' % csvf]
        p = subprocess.run(cmd, capture_output=True, text=True)
        ok = p.returncode == 2 and "actuation.profile" in p.stderr
        print(f"sampled --via firmware: exit {p.returncode}: {p.stderr.strip()}")
        bad += not ok
    print(f"{2 - bad} passed, {bad} failed")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
