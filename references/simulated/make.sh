#!/usr/bin/env bash
# Regenerates the simulated reference motions of this folder with `longjump simulate`
# (README.md says what each is). Run from anywhere: scripts/../references/simulated/make.sh
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
LJ="${LONGJUMP:-$here/../../build/longjump}"
PY=/usr/bin/python3
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# A start posture: the reference posture (soles on the ground), the left leg tucked up so that
# only the right foot (or the blade) can touch, moving forward and down.
start() {  # subject, output, speed, vertical speed, lift (m)
  "$LJ" simulate --subject "$1" --variant 2d+ --phases flight --duration 0.001 --height 0 \
    -o "$tmp/posture.csv" > /dev/null
  "$PY" - "$tmp/posture.csv" "$2" "$3" "$4" "$5" <<'PYEOF'
import csv, sys
src, out, vx, vz, lift = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5])
rows = list(csv.DictReader(open(src)))
r = rows[0]
dofs = [k for k in r if k + "_qdot" in r]
q = {k: float(r[k]) for k in dofs}
q["hip_l_flexion"] = 0.6
q["knee_l"] = 1.0
q["pelvis_tz"] += lift
names = dofs + [d + "_qdot" for d in dofs]
with open(out, "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(names)
    w.writerow([q[d] for d in dofs] + [vx if d == "pelvis_tx" else vz if d == "pelvis_tz" else 0 for d in dofs])
PYEOF
}

# push-off: nonamputee, right forefoot touchdown and push-off (knee and ankle extensors).
start nonamputee "$tmp/start.csv" 3.0 -0.5 0.05
printf 't,knee_r_tau,ankle_r_flexion_tau\n0,-100,-60\n1,-100,-60\n' > "$here/push_off_torques.csv"
"$LJ" simulate --subject nonamputee --variant 2d+ --initial "$tmp/start.csv" \
  --phases flight,touchdown:toe_r,contact:toe_r,flight --duration 0.2,0,0.2,0.06 \
  --torques "$here/push_off_torques.csv" -o "$here/push_off.csv"

# flight: nonamputee, 0.3 s of flight with a scissor kick of the hips.
start nonamputee "$tmp/start.csv" 8.0 1.5 0.3
printf 't,hip_r_flexion_tau,hip_l_flexion_tau\n0,60,-60\n0.3,-60,60\n' > "$here/flight_torques.csv"
"$LJ" simulate --subject nonamputee --variant 2d+ --initial "$tmp/start.csv" \
  --phases flight --duration 0.3 --torques "$here/flight_torques.csv" -o "$here/flight.csv"

# blade: amputee, blade touchdown, stance on the RSP (k = 3150 N m/rad) and flight.
start amputee "$tmp/start.csv" 4.0 -1.0 0.01
# The knee torque starts at the touchdown (about 10 ms): applied in the flight it swings the
# free blade, which then lands spinning and is pulled into the ground (README).
printf 't,knee_r_tau\n0,0\n0.01,0\n0.03,-80\n1,-80\n' > "$here/blade_torques.csv"
"$LJ" simulate --subject amputee --variant 2d+ --initial "$tmp/start.csv" \
  --phases flight,touchdown:rsp_tip,contact:rsp_tip,flight --duration 0.2,0,0.25,0.06 \
  --torques "$here/blade_torques.csv" -o "$here/blade.csv"

# The simulations' own ground reaction during each contact, in the form of the sprint's plate
# files (time, force_x/y/z): the truth a reconstruction's GRF is compared with.
for name in push_off blade; do
  "$PY" - "$here/$name.csv" "$here/${name}_contact1_grf.csv" <<'PYEOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
legend = None
contact = [r for r in rows if float(r["grf_z"]) != 0.0]
with open(sys.argv[2], "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["time", "force_x", "force_y", "force_z"])
    for r in contact:
        w.writerow([r["t"], r["grf_x"], r["grf_y"], r["grf_z"]])
PYEOF
done
