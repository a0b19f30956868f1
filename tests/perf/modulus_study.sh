#!/bin/bash
# Modulus study of the drop test on the reduced wheel (configs/rdt/small.yaml):
# the identified model at the spheres' softened modulus (1e7 Pa, the benchmark
# case's) and stiffer ones, several fill seeds each (one drop is one sample:
# the charge's arrangement differs from seed to seed, as from drop to drop).
# The chainmail's links are held at 5e4 N/m (about what the automatic choice
# gives at 1e7 Pa), since the automatic stiffness follows the step, which
# follows the modulus: only the spheres' modulus changes.
#   bash tests/perf/modulus_study.sh [PFWHEEL] [OUT] [SEEDS] [MODULI...]
# Writes OUT/E<modulus>_s<seed>/ runs and prints one table (and OUT/study.json).
set -euo pipefail
PFWHEEL=${1:-build/release/src/cli/pfwheel}
OUT=${2:-out/modulus_study}
SEEDS=${3:-3}
shift 3 || true
MODULI=("$@")
[ ${#MODULI[@]} -eq 0 ] && MODULI=(1e7 1e8)
mkdir -p "$OUT"
for e in "${MODULI[@]}"; do
  for s in $(seq 1 "$SEEDS"); do
    d="$OUT/E${e}_s${s}"
    [ -f "$d/summary.json" ] && continue
    OMP_WAIT_POLICY=passive "$PFWHEEL" run configs/rdt/small.yaml --quiet --threads 1 --out "$d" \
      --set materials[0].youngs_modulus_pa="$e" --set time.seed="$s" \
      --set carcass.link_stiffness_n_per_m=5e4 || true
  done
done
/usr/bin/python3 - "$OUT" <<'PY'
import json, pathlib, sys, statistics as st
out = pathlib.Path(sys.argv[1])
rows = {}
for p in sorted(out.glob("E*_s*/summary.json")):
    s = json.loads(p.read_text())
    e = p.parent.name.split("_")[0][1:]
    rows.setdefault(e, []).append(s)
table = {}
print(f"{'E_pa':>8} {'n':>2} {'step_s':>9} {'wall_s':>7} {'zeta':>15} {'fd_hz':>13} {'k_kN_per_m':>13} {'balance_%':>9}")
for e, runs in sorted(rows.items(), key=lambda kv: float(kv[0])):
    ok = [r for r in runs if r.get("identified")]
    def ms(key, scale=1.0):
        v = [r["identified"][key] * scale for r in ok]
        return (st.mean(v), st.stdev(v) if len(v) > 1 else 0.0) if v else (float("nan"), 0.0)
    z, f, k = ms("zeta"), ms("fd_hz"), ms("k_N_per_m", 1e-3)
    wall = st.median(r["wall_seconds"] for r in runs)
    bal = max(abs(r["energy_balance"]["relative_error"]) for r in runs) * 100
    table[e] = dict(n=len(ok), step_s=runs[0]["time_step_s"], wall_s=wall, zeta=z, fd_hz=f, k_kN_per_m=k,
                    worst_balance_pct=bal, escaped=sum(r["escaped"] for r in runs))
    print(f"{float(e):8.1e} {len(ok):2d} {runs[0]['time_step_s']:9.3g} {wall:7.1f} {z[0]:7.3f}+-{z[1]:6.3f} "
          f"{f[0]:6.2f}+-{f[1]:5.2f} {k[0]:6.1f}+-{k[1]:5.1f} {bal:9.2f}")
(out / "study.json").write_text(json.dumps(table, indent=1))
PY
