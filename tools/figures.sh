#!/usr/bin/env bash
# Regenerate the paper's figures with this project's simulators (docs/figures.md says what each
# shows beside the paper's numbers):
#   tools/figures.sh fig2ad | fig2e | fig3ab | fig3cd | fig4d | fig4p | all
#   tools/figures.sh fig3ab_periodic | fig2e_periodic   (on the limit cycle: run.mode periodic)
#   tools/figures.sh arrays   (4 cilia swept over lag and spacing; about 30 minutes on 2 cores)
#   tools/figures.sh fig3_hydro | fig3_hydro_periodic | fig_wall | fig4d_hydro (interactions
#   against RFT; 4-13 minutes each on the shared machine, the N = 40 runs with interactions
#   dominating)
# Builds the host preset if needed; work directories under build/figures/, PNGs copied to
# docs/figures/, the numbers of each figure printed and written to docs/figures/<fig>.txt.
# Environment: CILIUM (the binary, default build/host/host/cilium), THREADS (sweep threads,
# default all cores). `all` takes about 10 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
top=$PWD
work=$top/build/figures
docs=$top/docs/figures
mkdir -p "$work" "$docs"
if [ -z "${CILIUM:-}" ]; then
  cmake --preset host >/dev/null
  cmake --build --preset host --target cilium >/dev/null
  CILIUM=$top/build/host/host/cilium
fi
threads=()
[ -n "${THREADS:-}" ] && threads=(--threads "$THREADS")

# Run a cilium command into a fresh --out DIR (removed first: nothing of an earlier run is
# kept); a failure stops the script, naming the command and its exit status.
fresh() { # cilium arguments (with --out DIR)...
  local prev="" a dir=""
  for a in "$@"; do
    [ "$prev" = "--out" ] && dir=$a
    prev=$a
  done
  [ -n "$dir" ] && rm -rf "$dir"
  local rc=0
  "$CILIUM" "$@" -q || rc=$?
  if [ "$rc" -ne 0 ]; then
    echo "figures.sh: FAILED (exit $rc): cilium $*" >&2
    exit 1
  fi
}

# A sweep that resumes what an earlier run of the same sweep left in its --out DIR (the
# periodic maps are long), and goes on when some points failed (exit 1: their rows say so).
resumed() { # cilium sweep arguments...
  local rc=0
  "$CILIUM" "$@" -q || rc=$?
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 1 ]; then
    echo "figures.sh: FAILED (exit $rc): cilium $*" >&2
    exit 1
  fi
}

# A periodic sweep's rows beside the 20-periods-from-rest rows of the same grid points (a
# table of fig3ab.txt), with the orbits' iterations and mu_max from the points' summaries;
# "*" marks a point whose 20-period run had not become periodic.
beside() { # csv sweep-dir fig3ab.txt section-title out-file
  python3 - "$@" <<'EOF'
import csv, json, sys
path, sdir, ref, title, out = sys.argv[1:6]
rows = list(csv.DictReader(open(path)))
old, cur = {}, None
for line in open(ref):
    line = line.rstrip("\n")
    if not line.startswith("|"):
        cur = line.rstrip(":")
        continue
    cells = [c.strip() for c in line.strip("|").split("|")]
    if cur != title or cells[0] == "filament.stiffness.E_R" or cells[0].startswith("---"):
        continue
    old[(float(cells[0]), float(cells[1]))] = cells
def f(v):
    try:
        x = float(v)
        return "nan" if x != x else "%.3g" % x
    except ValueError:
        return v
lines = ["| E_R | E_L/E_R | K | K_max | s_max | Fbar/Fbar_sym | iterations (run, ref), mu_max | "
         "20 periods from rest: K, K_max, s_max, Fbar/Fbar_sym |", "|" + "---|" * 8]
for r in rows:
    er, ra = float(r["filament.stiffness.E_R"]), float(r["filament.stiffness.ratio"])
    try:
        s = json.load(open("%s/points/%s/summary.json" % (sdir, r["index"])))
    except OSError:
        s = {}
    p, q = s.get("periodic", {}), s.get("periodic_reference", {})
    if r["status"] == "ok":
        it = "%s, %s, %.3g" % (p.get("iterations", "?"), q.get("iterations", "?"), p.get("mu_max", float("nan")))
        lc = [f(r[k]) for k in ("K", "K_max", "s_max", "pin_force_ratio")]
    else:
        msg = p.get("message") or q.get("message") or r["status"]
        it = "no orbit: " + msg.replace("periodic: ", "")[:90]
        lc = ["-"] * 4
    o = old.get((er, ra))
    if o:
        star = "*" if o[7] != "nan" and float(o[7]) >= 20 else ""
        fr = "%s, %s, %s, %s%s" % (o[3], o[4], o[5], o[6], " " + star if star else "")
    else:
        fr = "-"
    lines.append("| %s | %s | %s | %s | %s |" % (f(er), f(ra), " | ".join(lc), it, fr))
text = "\n".join(lines) + "\n"
open(out, "a").write(text)
sys.stdout.write(text)
EOF
}

# A table of some columns of a sweep.csv (python3, standard library).
table() { # csv out-file columns...
  python3 - "$@" <<'EOF'
import csv, sys
path, out, cols = sys.argv[1], sys.argv[2], sys.argv[3:]
rows = list(csv.DictReader(open(path)))
def fmt(v):
    try:
        x = float(v)
        return v if x != x else "%.3g" % x
    except ValueError:
        return v
lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
lines += ["| " + " | ".join(fmt(r.get(c, "")) for c in cols) + " |" for r in rows]
text = "\n".join(lines) + "\n"
open(out, "a").write(text)
sys.stdout.write(text)
EOF
}

# Some metrics of summary.json files, one row each.
summaries() { # out-file label=dir...
  python3 - "$@" <<'EOF'
import json, sys
out = sys.argv[1]
keys = ["K", "K_max", "s_max", "pin_force_ratio", "tip_amplitude", "pin_force_mean"]
lines = ["| case | " + " | ".join(keys) + " | periods | warnings |", "|" + "---|" * (len(keys) + 3)]
for arg in sys.argv[2:]:
    label, d = arg.rsplit("=", 1)
    s = json.load(open(d + "/summary.json"))
    m, r = s.get("metrics", {}), s.get("run", {})
    per = "%s%s" % (r.get("periods_run", "?"), " (periodic)" if r.get("stopped_periodic") else "")
    w = "secant above 11.016 (depends on N)" if any("11.016" in x for x in s.get("warnings", [])) else ""
    lines.append("| %s | " % label + " | ".join("%.3g" % m[k] if k in m else "" for k in keys)
                 + " | %s | %s |" % (per, w))
text = "\n".join(lines) + "\n"
open(out, "a").write(text)
sys.stdout.write(text)
EOF
}

fig2ad() {
  echo "== Fig. 2a-d: beam, E_L = E_R = 1e-4 and E_L = 1e-3, E_R = 1e-4 (A = 0.1, 20 periods)"
  fresh sim scenes/paper/beam-uniform.json --out "$work/fig2_uniform"
  fresh sim scenes/paper/beam-differential.json --out "$work/fig2_differential"
  cp "$work/fig2_uniform/beat.png" "$docs/fig2a.png"
  cp "$work/fig2_differential/beat.png" "$docs/fig2b.png"
  cp "$work/fig2_uniform/centred.png" "$docs/fig2c.png"
  cp "$work/fig2_differential/centred.png" "$docs/fig2d.png"
  python3 - "$work" "$docs/fig2ad.txt" <<'EOF'
import json, sys
w, out = sys.argv[1], sys.argv[2]
lines = []
for c in ("uniform", "differential"):
    m = json.load(open("%s/fig2_%s/summary.json" % (w, c)))["metrics"]
    lines.append("%s: decay_length %.5g (L2 fit %.5g), tip_amplitude %.4g" %
                 (c, m["decay_length"], m["decay_length_l2"], m["tip_amplitude"]))
open(out, "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
EOF
}

fig2e() {
  echo "== Fig. 2e: l/l_0 against E_L/E_R (beam, E_R = 1e-4, 20 periods from rest, grid 201, order 4)"
  rm -f "$docs/fig2e.txt"
  for law in secant tangent; do
    fresh sweep scenes/paper/beam-differential.json "${threads[@]}" \
      --set filament.stiffness.law=tanh-$law --set 'outputs=["decay_length","decay_length_ratio"]' \
      --grid filament.stiffness.ratio=1,2,5,10,20 --out "$work/fig2e_$law" \
      --map decay_length_ratio --map decay_length_ratio_l2 \
      --map decay_length_ratio_harmonic_estimate --title "l/l_0, tanh-$law, E_R = 1e-4"
    cp "$work/fig2e_$law/map-decay_length_ratio.png" "$docs/fig2e_$law.png"
    echo "tanh-$law:" | tee -a "$docs/fig2e.txt"
    table "$work/fig2e_$law/sweep.csv" "$docs/fig2e.txt" filament.stiffness.ratio status \
      decay_length decay_length_ratio decay_length_ratio_l2 decay_length_ratio_harmonic_estimate
  done
}

fig3ab() {
  echo "== Fig. 3a-b: K and Fbar/Fbar_sym over E_R and E_L/E_R (N = 40, A = pi/2, <= 20 periods)"
  rm -f "$docs/fig3ab.txt"
  local er=filament.stiffness.E_R=1e-4,2.5e-4,6.3e-4,1e-3,1.6e-3,4e-3
  for law in secant tangent; do
    fresh sweep scenes/paper/fig3_ER1.6e-3_ratio10_$law.json "${threads[@]}" \
      --set run.periods=20 --set 'outputs=["K"]' --grid "$er" \
      --grid filament.stiffness.ratio=1,3,10,30,100,1000 --out "$work/fig3_$law" \
      --metric K --metric K_max --metric s_max --metric pin_force_ratio --metric pin_force_mean \
      --metric run.periods_run --map K --map K_max --map s_max --map pin_force_ratio --title "tanh-$law"
    for m in K pin_force_ratio; do cp "$work/fig3_$law/map-$m.png" "$docs/fig3_${law}_$m.png"; done
    echo "tanh-$law:" | tee -a "$docs/fig3ab.txt"
    table "$work/fig3_$law/sweep.csv" "$docs/fig3ab.txt" filament.stiffness.E_R \
      filament.stiffness.ratio status K K_max s_max pin_force_ratio run.periods_run
  done
  # above E_L/E_R = 11.016 the secant law is ill-posed: the same case on 20, 40, 80 links
  for law in secant tangent; do
    fresh sweep scenes/paper/fig3_ER1e-4_ratio1000_$law.json "${threads[@]}" \
      --set run.periods=20 --set 'outputs=["K"]' --grid filament.links=20,40,80 \
      --out "$work/fig3_links_$law" --metric K --metric K_max --metric s_max \
      --metric pin_force_ratio --metric run.periods_run --map K --map K_max \
      --title "E_R = 1e-4, E_L/E_R = 1000, tanh-$law: against N"
    echo "tanh-$law, E_R = 1e-4, E_L/E_R = 1000, against N:" | tee -a "$docs/fig3ab.txt"
    table "$work/fig3_links_$law/sweep.csv" "$docs/fig3ab.txt" filament.links status K K_max \
      s_max pin_force_ratio run.periods_run
  done
  # the locking limit taken exactly: hinge law, positive curvature forbidden, E = E_R
  fresh sweep scenes/paper/fig4d_hinge.json "${threads[@]}" --set run.periods=20 \
    --set 'outputs=["K"]' --grid filament.stiffness.E=1e-4,2.5e-4,6.3e-4,1e-3,1.6e-3,4e-3 \
    --out "$work/fig3_hinge" --metric K --metric K_max --metric s_max --metric pin_force_ratio \
    --metric run.periods_run --map K --map K_max --map pin_force_ratio \
    --title "locking hinge (E_L = infinity)"
  cp "$work/fig3_hinge/map-K.png" "$docs/fig3_hinge_K.png"
  echo "locking hinge:" | tee -a "$docs/fig3ab.txt"
  table "$work/fig3_hinge/sweep.csv" "$docs/fig3ab.txt" filament.stiffness.E status K K_max \
    s_max pin_force_ratio run.periods_run
}

# Fig. 3a-b on the limit cycle: every grid point's periodic orbit (run.mode periodic, the
# orbit to 1e-5 rad, continuation along the grid), beside fig3ab.txt's 20-period values.
fig3ab_periodic() {
  echo "== Fig. 3a-b on the limit cycle (N = 40, A = pi/2, run.mode periodic, continuation)"
  rm -f "$docs/fig3ab_periodic.txt"
  local er=filament.stiffness.E_R=1e-4,2.5e-4,6.3e-4,1e-3,1.6e-3,4e-3
  for law in secant tangent; do
    resumed sweep scenes/paper/fig3_ER1.6e-3_ratio10_$law.json "${threads[@]}" \
      --set run.mode=periodic --set run.periodic_tol=1e-5 --set 'outputs=["K"]' --grid "$er" \
      --grid filament.stiffness.ratio=1,3,10,30,100,1000 --out "$work/fig3p_$law" \
      --metric K --metric K_max --metric s_max --metric pin_force_ratio --metric pin_force_mean \
      --map K --map pin_force_ratio --title "tanh-$law, limit cycle"
    for m in K pin_force_ratio; do
      [ -f "$work/fig3p_$law/map-$m.png" ] && cp "$work/fig3p_$law/map-$m.png" "$docs/fig3p_${law}_$m.png"
    done
    echo "tanh-$law:" | tee -a "$docs/fig3ab_periodic.txt"
    beside "$work/fig3p_$law/sweep.csv" "$work/fig3p_$law" "$docs/fig3ab.txt" "tanh-$law" \
      "$docs/fig3ab_periodic.txt"
  done
}

# Fig. 2e on the limit cycle: l/l_0 of both tanh laws, each run and its E_L = E_R reference on
# their periodic orbits (beam, grid 201, order 4, the scene's rtol 1e-8, orbit to 1e-7).
fig2e_periodic() {
  echo "== Fig. 2e on the limit cycle: l/l_0 against E_L/E_R (beam, run.mode periodic)"
  rm -f "$docs/fig2e_periodic.txt"
  for law in tangent secant; do # the well-posed law first: the secant at 20 is slow
    resumed sweep scenes/paper/beam-differential.json "${threads[@]}" \
      --set filament.stiffness.law=tanh-$law --set 'outputs=["decay_length","decay_length_ratio"]' \
      --set run.mode=periodic --set run.periodic_tol=1e-7 --grid filament.stiffness.ratio=1,2,5,10,20 \
      --out "$work/fig2ep_$law" --map decay_length_ratio --title "l/l_0 on the limit cycle, tanh-$law"
    echo "tanh-$law:" | tee -a "$docs/fig2e_periodic.txt"
    table "$work/fig2ep_$law/sweep.csv" "$docs/fig2e_periodic.txt" filament.stiffness.ratio \
      status decay_length decay_length_ratio decay_length_ratio_l2
  done
}

fig3cd() {
  echo "== Fig. 3c-d: waveforms and curvature kymographs (tanh-secant; the locking hinge beside 1000)"
  rm -f "$docs/fig3cd.txt"
  local args=() er r
  for er in 1.6e-3 1e-4; do
    for r in 1 10 1000; do
      fresh sim scenes/paper/fig3_ER${er}_ratio${r}_secant.json --set run.periods=20 \
        --out "$work/fig3cd_${er}_$r"
      cp "$work/fig3cd_${er}_$r/waveform.png" "$docs/fig3cd_ER${er}_ratio${r}_waveform.png"
      cp "$work/fig3cd_${er}_$r/kymograph.png" "$docs/fig3cd_ER${er}_ratio${r}_kymograph.png"
      args+=("E_R=$er E_L/E_R=$r secant=$work/fig3cd_${er}_$r")
    done
    fresh sim scenes/paper/fig4d_hinge.json --set filament.stiffness.E=$er --set run.periods=20 \
      --set 'outputs=["tip","curvature","K","pin_force","plots"]' --out "$work/fig3cd_${er}_hinge"
    cp "$work/fig3cd_${er}_hinge/waveform.png" "$docs/fig3cd_ER${er}_hinge_waveform.png"
    cp "$work/fig3cd_${er}_hinge/kymograph.png" "$docs/fig3cd_ER${er}_hinge_kymograph.png"
    args+=("E_R=$er locking hinge=$work/fig3cd_${er}_hinge")
  done
  summaries "$docs/fig3cd.txt" "${args[@]}"
}

fig4d() {
  echo "== Fig. 4d: the rig's simulated beat (E_R = 2e-3, E_L >> E_R; and the rig scene)"
  rm -f "$docs/fig4d.txt"
  fresh sim scenes/paper/fig4d_secant.json --out "$work/fig4d_secant"
  fresh sim scenes/paper/fig4d_hinge.json --out "$work/fig4d_hinge"
  fresh sim scenes/rig.json --out "$work/rig"
  cp "$work/fig4d_secant/waveform.png" "$docs/fig4d_secant_waveform.png"
  cp "$work/fig4d_hinge/waveform.png" "$docs/fig4d_hinge_waveform.png"
  cp "$work/rig/waveform.png" "$docs/fig4d_rig_waveform.png"
  # the rig's net pumping force and a far-field (Stokeslet) estimate of the tracer drift per
  # cycle: u = F (I + r r^T / r^2) / (8 pi mu r), averaged over a cycle; with free hinges F
  # scales with 1/T, so the drift per cycle u T does not depend on the period
  python3 - "$work/rig/summary.json" "$docs/fig4d.txt" <<'EOF'
import json, math, sys
s = json.load(open(sys.argv[1]))
m, sc = s["metrics"], s["scene"]
F = m["pump_force"]
Fm = math.hypot(*F)
mu, T = sc["fluid"]["viscosity"], sc["actuation"]["period"]
lines = ["rig: mean |F_pin| %.3g mN, net pumping force (%.3g, %.3g) mN, |F| %.3g mN, tip amplitude %.3g cm"
         % (m["pin_force_mean"] * 1e3, F[0] * 1e3, F[1] * 1e3, Fm * 1e3, m["tip_amplitude"] * 100)]
for r in (0.03, 0.06, 0.12):
    along = Fm / (4 * math.pi * mu * r) * T * 100
    across = Fm / (8 * math.pi * mu * r) * T * 100
    lines.append("Stokeslet drift per cycle at r = %g cm: %.2g cm along the force, %.2g cm across it"
                 % (r * 100, along, across))
open(sys.argv[2], "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
EOF
}

# Fig. 4 pumping (docs/figures.md): the rig's predicted tracer drift per beat in the beat plane
# at 2 to 12 cm from the base, along the mean force on the fluid (the power stroke's direction)
# and across it on either side; RFT (one-way) and Stokeslets (interactions), and the Stokeslet
# flow with a no-slip wall or a free surface 9 cm from the beat plane (one-way: the tank's
# bottom or the glycerin's surface half its depth away)
fig4p() {
  echo "== Fig. 4: pumping, the rig's tracer drift per beat"
  rm -f "$docs/fig4p.txt"
  local base=(--set run.periods=4 --set run.samples_per_period=100)
  local st=(--set fluid.model=stokeslets --set fluid.coefficients=null)
  fresh sim scenes/rig.json "${base[@]}" "${st[@]}" --set 'outputs=["tip","pin_force"]' \
    --out "$work/fig4p_dir"
  local pts
  pts=$(python3 - "$work/fig4p_dir/summary.json" <<'EOF'
import json, math, sys
F = json.load(open(sys.argv[1]))["metrics"]["pump_force"]
l = math.hypot(*F)
e, p = (F[0] / l, F[1] / l), (-F[1] / l, F[0] / l)
pts = []
for d in (0.02, 0.04, 0.06, 0.08, 0.10, 0.12):
    for v in (e, p, (-p[0], -p[1])):
        pts += [round(d * v[0], 6), round(d * v[1], 6), 0.0]
print(json.dumps(pts))
EOF
)
  local tr=(--set "tracers={\"points\":$pts,\"beats\":12}")
  fresh sim scenes/rig.json "${base[@]}" "${tr[@]}" --set 'outputs=["tip","pin_force","tracers"]' \
    --out "$work/fig4p_rft"
  fresh sim scenes/rig.json "${base[@]}" "${st[@]}" "${tr[@]}" \
    --set 'outputs=["tip","pin_force","tracers","flow"]' \
    --set 'flow={"extent":[-0.14,0.14,-0.14,0.14],"grid":[57,57],"frames":0}' \
    --out "$work/fig4p_st"
  fresh sim scenes/rig.json "${base[@]}" "${st[@]}" "${tr[@]}" \
    --set 'outputs=["tip","pin_force","tracers"]' --set 'flow={"boundary":"wall","depth":0.09}' \
    --out "$work/fig4p_wall"
  fresh sim scenes/rig.json "${base[@]}" "${st[@]}" "${tr[@]}" \
    --set 'outputs=["tip","pin_force","tracers"]' \
    --set 'flow={"boundary":"free_surface","depth":0.09}' --out "$work/fig4p_free"
  cp "$work/fig4p_st/tracers.png" "$docs/fig4p_tracers.png"
  cp "$work/fig4p_st/flow.png" "$docs/fig4p_flow.png"
  cp "$work/fig4p_rft/tracers.png" "$docs/fig4p_tracers_rft.png"
  python3 - "$docs/fig4p.txt" "$work" <<'EOF'
import csv, json, math, sys
out, work = sys.argv[1], sys.argv[2]
cases = [("RFT (one-way)", "fig4p_rft"), ("Stokeslets", "fig4p_st"),
         ("Stokeslets + wall at 9 cm", "fig4p_wall"),
         ("Stokeslets + free surface at 9 cm", "fig4p_free")]
S = {c: json.load(open("%s/%s/summary.json" % (work, c))) for _, c in cases}
D = {c: list(csv.DictReader(open("%s/%s/tracers_drift.csv" % (work, c)))) for _, c in cases}
F = S["fig4p_st"]["metrics"]["pump_force"]
l = math.hypot(*F)
e = (F[0] / l, F[1] / l)
lines = []
for lab, c in cases:
    m, t = S[c]["metrics"], S[c]["tracers"]
    lines.append("%s: net force on the fluid (%.3g, %.3g) mN, mean |F_pin| %.3g mN, tip amplitude "
                 "%.3g cm; tracers: %d steps, largest drift change with half the samples %.2g cm"
                 % (lab, m["pump_force"][0] * 1e3, m["pump_force"][1] * 1e3,
                    m["pin_force_mean"] * 1e3, m["tip_amplitude"] * 100, t["steps"],
                    t.get("drift_half_samples_diff", float("nan")) * 100))
lines.append("")
lines.append("drift per beat (cm): the component along the mean force (the power stroke), "
             "in brackets the drift's size")
lines.append("")
lines += ["| where | d (cm) | " + " | ".join(lab for lab, _ in cases) + " |",
          "|" + "---|" * (2 + len(cases))]
names = ["along", "across (+)", "across (-)"]
for i in range(len(D["fig4p_st"])):
    r0 = D["fig4p_st"][i]
    d = math.hypot(float(r0["x0"]), float(r0["y0"])) * 100
    row = "| %s | %.0f |" % (names[i % 3], d)
    for _, c in cases:
        r = D[c][i]
        a = (float(r["dx"]) * e[0] + float(r["dy"]) * e[1]) * 100
        row += " %.3g (%.3g) |" % (a, float(r["drift"]) * 100)
    lines.append(row)
text = "\n".join(lines) + "\n"
open(out, "w").write(text)
sys.stdout.write(text)
EOF
}

# Arrays (docs/figures.md "Arrays: flux and efficiency against lag and spacing"; docs/flow.md
# section 9): a row of 4 of the rig's cilia above a no-slip wall 1.5 cm below their bases,
# Stokeslets (the interactions), swept over the phase lag between neighbours and the spacing;
# the flux and efficiency per cilium beside a lone cilium's. The drive's amplitude ramps up over
# the first half period (every cilium starts upright, so no two overlap at rest whatever the
# lag). 8 periods, the last one recorded at 400 samples: the lone beat has nearly settled by
# then (its last period's flux moves by 1.3 % from 10 to 30 periods), and the period mean of the
# hinged beat, whose rates jump when a hinge locks, needs that many samples (at 24 a period it
# is off by up to 25 %, which is what made the first, 3-period version of this map unreadable).
# 2 cells per link, rtol 1e-5. (With the wall 2 mm below the bases the rig's beat drifts
# towards it period after period and touches it by the sixth.)
arrays() {
  echo "== Arrays: flux and efficiency per cilium against the phase lag and the spacing"
  rm -f "$docs/arrays.txt"
  local base=(--set fluid.model=stokeslets --set fluid.coefficients=null
    --set fluid.resolution=2 --set 'fluid.wall={"point":[0,-0.015],"normal":[0,1]}'
    --set actuation.centre=1.5707963267948966 --set actuation.amplitude=1.2
    --set actuation.ramp_periods=0.5 --set solver.rtol=1e-5 --set solver.atol=1e-7
    --set run.periods=8 --set run.samples_per_period=400 --set 'outputs=["tip","pumping"]')
  local lags=(-2.4 -1.8 -1.2 -0.6 0 0.6 1.2 1.8 2.4)
  fresh sim scenes/rig.json "${base[@]}" --out "$work/arrays_lone"
  resumed sweep scenes/rig.json "${base[@]}" "${threads[@]}" --set 'cilia={"count":4}' \
    --grid "cilia.phase_lag=$(IFS=,; echo "${lags[*]}")" --grid cilia.spacing=0.075,0.12 \
    --metric pump_flux_per_cilium --metric pump_efficiency_per_cilium --metric pump_flux \
    --metric pump_efficiency --map pump_flux_per_cilium --map pump_efficiency_per_cilium \
    --title "4 rig cilia above a wall (Stokeslets)" --out "$work/arrays_sweep"
  cp "$work/arrays_sweep/map-pump_flux_per_cilium.png" "$docs/arrays_flux.png"
  cp "$work/arrays_sweep/map-pump_efficiency_per_cilium.png" "$docs/arrays_efficiency.png"
  # the same drives (phase i lag of cilium i) each alone: what the row would pump without
  # interactions; a settled beat's period mean does not depend on the drive's phase, so their
  # spread is the map's resolution (what sampling and settling leave)
  local phases
  phases=$(python3 -c 'import sys; print(",".join(sorted({"%g" % (round(i * float(l), 6) + 0.0) for l in sys.argv[1:] for i in range(4)}, key=float)))' "${lags[@]}")
  resumed sweep scenes/rig.json "${base[@]}" "${threads[@]}" --grid "actuation.phase=$phases" \
    --metric pump_flux --metric pump_power --metric pump_efficiency --out "$work/arrays_alone"
  python3 - "$work/arrays_lone/summary.json" "$work/arrays_sweep/sweep.csv" \
    "$work/arrays_alone/sweep.csv" "$docs/arrays.txt" <<'EOF'
import csv, json, math, sys
lone = json.load(open(sys.argv[1]))["pumping"]
q1, p1, e1 = lone["flux"], lone["power_mean"], lone["efficiency"]
alone = {}
for r in csv.DictReader(open(sys.argv[3])):
    if r["status"] == "ok" and r["pump_flux"]:
        alone[round(float(r["actuation.phase"]), 6)] = (float(r["pump_flux"]),
                                                        float(r["pump_power"]),
                                                        float(r["pump_efficiency"]))
K = 4
rows = [r for r in csv.DictReader(open(sys.argv[2]))]
sync = {}
for r in rows:
    if r["status"] == "ok" and r["pump_flux_per_cilium"] and abs(float(r["cilia.phase_lag"])) < 1e-9:
        sync[float(r["cilia.spacing"])] = float(r["pump_efficiency_per_cilium"])
qs = [v[0] for v in alone.values()]
es = [v[2] for v in alone.values()]
lines = ["lone cilium (phase 0): flux %.4g m^3/s, power %.4g W, efficiency %.4g" % (q1, p1, e1),
         "the lone cilium at the row's %d drive phases: flux %.4g to %.4g (+-%.1f %% of their "
         "mean), efficiency %.4g to %.4g (+-%.1f %%)"
         % (len(qs), min(qs), max(qs), 50 * (max(qs) - min(qs)) / (sum(qs) / len(qs)), min(es),
            max(es), 50 * (max(es) - min(es)) / (sum(es) / len(es))),
         "%d cilia: per cilium (the mean cilium: Q/%d for P/%d); 'alone' = the same %d drives "
         "(phases i lag) each run alone, no interactions, averaged the same way" % (K, K, K, K),
         "| lag (rad) | spacing (cm) | flux per cilium (m^3/s) | / alone | efficiency per cilium "
         "| / alone | / lag 0 row |",
         "|---|---|---|---|---|---|---|"]
for r in rows:
    lag, sp = float(r["cilia.phase_lag"]), float(r["cilia.spacing"])
    if r["status"] != "ok" or not r["pump_flux_per_cilium"]:
        lines.append("| %.2f | %.1f | %s | | | | |" % (lag, sp * 100, r["status"]))
        continue
    q, e = float(r["pump_flux_per_cilium"]), float(r["pump_efficiency_per_cilium"])
    ph = [round(i * lag, 6) for i in range(K)]
    if all(p in alone for p in ph):
        qa = sum(alone[p][0] for p in ph) / K
        pa = sum(alone[p][1] for p in ph) / K
        ea = e1 * (qa / q1) ** 2 * (p1 / pa)
        ra, rea = "%.3f" % (q / qa), "%.3f" % (e / ea)
    else:
        ra = rea = "n/a"
    rs = "%.3f" % (e / sync[sp]) if sp in sync else "n/a"
    lines.append("| %.2f | %.1f | %.4g | %s | %.4g | %s | %s |" % (lag, sp * 100, q, ra, e, rea, rs))
text = "\n".join(lines) + "\n"
open(sys.argv[4], "w").write(text)
sys.stdout.write(text)
EOF
}

# ---- Interactions against RFT (docs/figures.md "Interactions against RFT") -------------------

# Runs `fresh ARGS` for each ;-separated argument list at once (the N = 40 runs with
# interactions are long: two of them share the two cores) and fails if any failed.
together() { # "cilium args..." ...
  local pids=() a rc=0 p
  for a in "$@"; do
    # shellcheck disable=SC2086 # each list is split into its words on purpose
    (fresh $a) &
    pids+=($!)
  done
  for p in "${pids[@]}"; do wait "$p" || rc=1; done
  [ "$rc" -eq 0 ] || { echo "figures.sh: FAILED: a run of: $*" >&2; exit 1; }
}

# One case under several fluid models, side by side: K (when computed), the mean |F_pin|, the
# peak |M_act| and the tip amplitude over the last period, each beside the first run's (the
# reference, RFT) as a relative difference, and the largest distance between the two tip
# positions at the same time of the last period, over the filament's length.
compare() { # out-file title period length label=dir...
  python3 - "$@" <<'EOF'
import csv, json, math, os, sys
out, title, T, L = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
runs = [a.rsplit("=", 1) for a in sys.argv[5:]]
def last(path, cols):
    rows = list(csv.DictReader(open(path)))
    t1 = float(rows[-1]["t"])
    return [tuple(float(r[c]) for c in cols) for r in rows if float(r["t"]) >= t1 - T - 1e-9 * max(1, t1)]
data = []
for label, d in runs:
    s = json.load(open(d + "/summary.json"))
    m = s["metrics"]
    tip = last(d + "/tip.csv", ("t", "x", "y"))
    mact = max(abs(v[0]) for v in last(d + "/pin_force.csv", ("M_act",)))
    data.append((label, m, tip, mact, s["run"]))
ref = data[0]
def rel(a, b):
    return "%+.1f %%" % (100 * (a / b - 1)) if b else "-"
rows = [("K", lambda m, mact: m.get("K")), ("K_max", lambda m, mact: m.get("K_max")),
        ("s_max", lambda m, mact: m.get("s_max")),
        ("Fbar/Fbar_sym", lambda m, mact: m.get("pin_force_ratio")),
        ("mean pin force", lambda m, mact: m.get("pin_force_mean")),
        ("peak actuator torque", lambda m, mact: mact),
        ("tip amplitude", lambda m, mact: m.get("tip_amplitude"))]
lines = [title + ":", "",
         "| | " + " | ".join(l for l, *_ in data) + " | " +
         " | ".join("%s vs %s" % (l, ref[0]) for l, *_ in data[1:]) + " |",
         "|" + "---|" * (1 + 2 * len(data) - 1)]
for name, get in rows:
    vals = [get(m, mact) for _, m, _, mact, _ in data]
    if all(v is None for v in vals):
        continue
    cells = ["%.4g" % v if v is not None else "-" for v in vals]
    diffs = [rel(v, vals[0]) if v is not None and vals[0] is not None else "-" for v in vals[1:]]
    lines.append("| %s | %s | %s |" % (name, " | ".join(cells), " | ".join(diffs)))
dist = []
for label, m, tip, mact, r in data[1:]:
    n = min(len(tip), len(ref[2]))
    dist.append("%.3g" % (max(math.hypot(a[1] - b[1], a[2] - b[2]) for a, b in
                                zip(tip[-n:], ref[2][-n:])) / L))
lines.append("| tip distance / L (max over the period) | - | %s | %s |"
             % (" | ".join(dist), " | ".join("" for _ in dist)))
lines.append("")
lines.append("periods run: " + ", ".join("%s %s" % (l, r["periods_run"]) for l, _, _, _, r in data))
text = "\n".join(lines) + "\n"
if os.path.exists(out) and os.path.getsize(out):
    text = "\n" + text  # a blank line between the tables, none at the end
open(out, "a").write(text)
sys.stdout.write(text)
EOF
}

# The last period's tip paths of the runs in one PNG (equal axes) and their actuator moments.
overlays() { # name period si|dim label=dir...
  local name=$1 T=$2 u=L tu="1/#gw" mu="C#dN#u #gw L#u3#d" a tips=() moms=()
  [ "$3" = si ] && u=m tu=s mu="N m"
  shift 3
  for a in "$@"; do
    tips+=("${a#*=}/tip.csv=${a%%=*}")
    moms+=("${a#*=}/pin_force.csv=${a%%=*}")
  done
  "$CILIUM" overlay -q --out "$docs/${name}_tip.png" --last "$T" --equal --xlabel "x ($u)" \
    --ylabel "y ($u)" --title "tip path, last period" "${tips[@]}"
  "$CILIUM" overlay -q --out "$docs/${name}_torque.png" --last "$T" --x t --y M_act \
    --xlabel "t ($tu)" --ylabel "M#dact#u ($mu)" --title "actuator moment, last period" "${moms[@]}"
}

rig7=(--set run.periods=7 --set solver.rtol=1e-7 --set solver.atol=1e-9)
fig3_outputs='outputs=["tip","shape","curvature","K","pin_force","plots"]'

fig3_hydro() {
  echo "== Interactions against RFT: the rig (7 periods) and Fig. 3, E_R = 1.6e-3, E_L/E_R = 10, secant (N = 40, 3 periods)"
  rm -f "$docs/fig3_hydro.txt"
  together "sim scenes/hydro/fig3_ER1.6e-3_ratio10_secant_stokeslets.json --out $work/h_fig3_st" \
    "sim scenes/hydro/rig_stokeslets.json --out $work/h_rig_st"
  fresh sim scenes/rig.json "${rig7[@]}" --out "$work/h_rig_rft"
  fresh sim scenes/paper/fig3_ER1.6e-3_ratio10_secant.json --set run.periods=3 \
    --set run.until_periodic=false --set "$fig3_outputs" --out "$work/h_fig3_rft"
  overlays fig3_hydro_rig 10 si "RFT=$work/h_rig_rft" "Stokeslets=$work/h_rig_st"
  overlays fig3_hydro_ER1.6e-3_ratio10 6.283185307179586 dim "RFT=$work/h_fig3_rft" \
    "Stokeslets=$work/h_fig3_st"
  compare "$docs/fig3_hydro.txt" "the rig, free space (SI: N, N m, m)" 10 0.06 \
    "RFT=$work/h_rig_rft" "Stokeslets=$work/h_rig_st"
  compare "$docs/fig3_hydro.txt" "Fig. 3, E_R = 1.6e-3, E_L/E_R = 10, tanh-secant, N = 40, 3 periods from rest" \
    6.283185307179586 1 "RFT=$work/h_fig3_rft" "Stokeslets=$work/h_fig3_st"
}

# The Fig. 3 filament of fig3_hydro on its periodic beat: both models until periodic (to 1e-4,
# at most 40 periods); about 7 minutes with interactions (some 6000 steps a period), 20 s under
# RFT.
fig3_hydro_periodic() {
  echo "== Interactions against RFT on the periodic beat: Fig. 3, E_R = 1.6e-3, E_L/E_R = 10, secant (N = 40)"
  local per="--set run.periods=40 --set run.until_periodic=true --set run.periodic_tol=1e-4"
  per="$per --set outputs=[\"tip\",\"K\",\"pin_force\"]"
  together "sim scenes/hydro/fig3_ER1.6e-3_ratio10_secant_stokeslets.json $per --out $work/h_fig3p_st" \
    "sim scenes/paper/fig3_ER1.6e-3_ratio10_secant.json $per --out $work/h_fig3p_rft"
  python3 - "$work/h_fig3p_rft/summary.json" "$work/h_fig3p_st/summary.json" \
    "$docs/fig3_hydro_periodic.txt" <<'EOF'
import json, sys
r, s = (json.load(open(p)) for p in sys.argv[1:3])
rows = [("K", "K"), ("K_max", "K_max"), ("s_max", "s_max"), ("Fbar/Fbar_sym", "pin_force_ratio"),
        ("mean pin force", "pin_force_mean"), ("tip amplitude", "tip_amplitude")]
out = ["Fig. 3, E_R = 1.6e-3, E_L/E_R = 10, tanh-secant, N = 40, on the periodic beat:", "",
       "| | RFT | Stokeslets | Stokeslets vs RFT |", "|---|---|---|---|"]
for name, key in rows:
    a, b = r["metrics"][key], s["metrics"][key]
    out.append(f"| {name} | {a:.4g} | {b:.4g} | {100 * (b / a - 1):+.1f} % |")
out += ["", "periods run: RFT %d (period-to-period change %.1e), Stokeslets %d (%.1e)"
        % (r["run"]["periods_run"], r["run"]["periodic_diff"], s["run"]["periods_run"],
           s["run"]["periodic_diff"])]
text = "\n".join(out) + "\n"
open(sys.argv[3], "w").write(text)
sys.stdout.write(text)
EOF
}

fig_wall() {
  echo "== Interactions against RFT beside a wall: the rig (20 periods) and Fig. 3 (N = 40, 2 periods), base on the wall"
  rm -f "$docs/fig_wall.txt"
  together "sim scenes/hydro/fig3_surface_wall.json --out $work/h_fig3s_wall" \
    "sim scenes/hydro/fig3_surface_free.json --out $work/h_fig3s_free"
  local c
  for c in rft free wall; do
    fresh sim scenes/hydro/rig_surface_$c.json --out "$work/h_rigs_$c"
  done
  fresh sim scenes/hydro/fig3_surface_rft.json --out "$work/h_fig3s_rft"
  overlays fig_wall_rig 10 si "RFT=$work/h_rigs_rft" "Stokeslets, free space=$work/h_rigs_free" \
    "Stokeslets, wall=$work/h_rigs_wall"
  overlays fig_wall_ER1.6e-3_ratio10 6.283185307179586 dim "RFT=$work/h_fig3s_rft" \
    "Stokeslets, free space=$work/h_fig3s_free" "Stokeslets, wall=$work/h_fig3s_wall"
  compare "$docs/fig_wall.txt" "the rig, base on the wall (SI: N, N m, m)" 10 0.06 \
    "RFT=$work/h_rigs_rft" "free=$work/h_rigs_free" "wall=$work/h_rigs_wall"
  compare "$docs/fig_wall.txt" "Fig. 3 filament, base on the wall, 2 periods from rest" \
    6.283185307179586 1 "RFT=$work/h_fig3s_rft" "free=$work/h_fig3s_free" "wall=$work/h_fig3s_wall"
}

fig4d_hydro() {
  echo "== Fig. 4d with interactions: the rig's beat (7 periods) and the locking hinge at E_R = 2e-3 (N = 40, 3 periods)"
  rm -f "$docs/fig4d_hydro.txt"
  together "sim scenes/hydro/fig4d_hinge_stokeslets.json --out $work/h_hinge_st" \
    "sim scenes/hydro/rig_stokeslets.json --out $work/h_rig4_st"
  fresh sim scenes/paper/fig4d_hinge.json --set run.periods=3 --set run.until_periodic=false \
    --set "$fig3_outputs" --out "$work/h_hinge_rft"
  fresh sim scenes/rig.json "${rig7[@]}" --out "$work/h_rig4_rft"
  cp "$work/h_rig4_st/waveform.png" "$docs/fig4d_hydro_rig_waveform.png"
  cp "$work/h_rig4_rft/waveform.png" "$docs/fig4d_hydro_rig_rft_waveform.png"
  cp "$work/h_hinge_st/waveform.png" "$docs/fig4d_hydro_hinge_waveform.png"
  cp "$work/h_hinge_rft/waveform.png" "$docs/fig4d_hydro_hinge_rft_waveform.png"
  overlays fig4d_hydro_hinge 6.283185307179586 dim "RFT=$work/h_hinge_rft" "Stokeslets=$work/h_hinge_st"
  compare "$docs/fig4d_hydro.txt" "Fig. 4d, locking hinge E_R = 2e-3, N = 40, 3 periods from rest" \
    6.283185307179586 1 "RFT=$work/h_hinge_rft" "Stokeslets=$work/h_hinge_st"
}

case "${1:-}" in
  fig2ad | fig2e | fig3ab | fig3cd | fig4d | fig4p | fig3ab_periodic | fig2e_periodic) "$1" ;;
  fig3_hydro | fig3_hydro_periodic | fig_wall | fig4d_hydro | arrays) "$1" ;;
  all) fig2ad; fig2e; fig3ab; fig3cd; fig4d; fig4p ;;
  *) echo "usage: tools/figures.sh fig2ad|fig2e|fig3ab|fig3cd|fig4d|fig4p|fig3ab_periodic|fig2e_periodic|fig3_hydro|fig3_hydro_periodic|fig_wall|fig4d_hydro|arrays|all" >&2; exit 2 ;;
esac
# 216-colour palette PNGs: a quarter of the size, same look (not the plots coloured along a
# smooth scale, whose curves and colour bar would band: kymographs, waveforms, Fig. 2a-d)
python3 tools/png_shrink.py $(ls "$docs"/*.png | grep -v -e kymograph -e waveform -e 'fig2[a-d]\.png')
du -sh "$docs"
