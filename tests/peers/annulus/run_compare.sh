#!/usr/bin/env bash
# pfwheel's annular drum against LAMMPS at one speed, from the same starting
# bed (README.md here). Needs lmp (apt-get install lammps) and Debian's python3.
#   tests/peers/annulus/run_compare.sh RPM [SPIN_UP_REV [WINDOW_REV [WORKDIR]]]
# e.g. tests/peers/annulus/run_compare.sh 93.83 3 4 /tmp/annulus_fr3
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
rpm=${1:?usage: run_compare.sh RPM [SPIN_UP_REV [WINDOW_REV [WORKDIR]]]}
spin=${2:-3}
window=${3:-4}
work=${4:-$(mktemp -d)}
pfwheel=${PFWHEEL:-$root/build/ci/src/cli/pfwheel}
py=/usr/bin/python3
mkdir -p "$work"
cd "$work"
# Steps at 5e-5 s: the settle of 0.5 s, whole revolutions, a sample every 5 degrees.
read -r nsettle nspin nwindow nsample duration < <($py -c "
dt = 5e-5; rev = 60.0 / $rpm / dt
print(round(0.5 / dt), round($spin * rev), round($window * rev), round(rev * 5 / 360), 0.5 + ($spin + $window) * 60.0 / $rpm + 0.01)")
"$pfwheel" run "$root/configs/drum_annulus.yaml" --out pfwheel_run --quiet --threads 2 \
  --set "walls[0].motion.rpm=$rpm" --set "walls[1].motion.rpm=$rpm" \
  --set "charge_measures.spin_up_revolutions=$spin" --set "charge_measures.revolutions=$window" \
  --set "time.duration_s=$duration"
$py "$here/make_data.py" pfwheel_run --out init.data
lmp -in "$here/in.lammps.annulus" -log lammps.log -screen none -var rpm "$rpm" -var nsettle "$nsettle" \
  -var nspin "$nspin" -var nwindow "$nwindow" -var nsample "$nsample"
$py "$here/charge_from_dump.py" dump.charge --rpm "$rpm" > lammps_charge.json
$py - <<PY
import json
p = json.load(open("pfwheel_run/summary.json"))["charge"]
l = json.load(open("lammps_charge.json"))
print(f"{'measure':28s} {'pfwheel':>10s} {'LAMMPS':>10s}")
for k in ("com_offset_mm", "com_angle_from_down_deg", "granular_temperature_frac", "fraction_near_wall",
          "fraction_corotating", "com_drift_mm"):
    f = lambda v: "null" if v is None else f"{v:10.4g}"
    print(f"{k:28s} {f(p.get(k))} {f(l.get(k))}")
PY
echo "outputs in $work"
