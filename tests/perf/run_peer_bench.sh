#!/usr/bin/env bash
# Side-by-side benchmark of pfwheel against LAMMPS and LIGGGHTS on the peers'
# drum case (20,000 spheres at 131 rpm, 10,000 steps from the same spun
# state; ../shared/peers/README.md). Runs interleave the codes so that the
# machine's noise falls on all of them alike; the summary quotes medians and
# ratios of medians.
#
#   bash tests/perf/run_peer_bench.sh [REPS] [STEPS]      (default 3, 10000)
#
# Env: PFWHEEL (binary, default build/release/src/cli/pfwheel),
#      PEERS (default ../shared/peers), OUT (default tests/perf/results).
# Writes OUT/<tag>.log, OUT/<tag>.time (/usr/bin/time -v), OUT/summary.md, OUT/summary.json.
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
REPS=${1:-3}
STEPS=${2:-10000}
PFWHEEL=${PFWHEEL:-$root/build/release/src/cli/pfwheel}
PEERS=${PEERS:-$root/../shared/peers}
OUT=${OUT:-$root/tests/perf/results}
[ -x "$PFWHEEL" ] || { echo "no pfwheel binary at $PFWHEEL (cmake --preset release && cmake --build --preset release)"; exit 2; }
need=()
command -v lmp >/dev/null || need+=(lammps)
command -v liggghts >/dev/null || need+=(liggghts)
command -v mpirun >/dev/null || need+=(openmpi-bin)
[ -x /usr/bin/time ] || need+=(time)
if ((${#need[@]})); then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq && apt-get install -y -qq "${need[@]}"
fi
mkdir -p "$OUT"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp "$PEERS"/in.lammps.bench "$PEERS"/common.lmp "$PEERS"/in.liggghts.bench "$PEERS"/drum_coarse.stl "$work"/
gunzip -c "$PEERS"/spun_clean.data.gz > "$work"/spun_clean.data
cp "$root"/tests/perf/drum_benchmark_spun.yaml "$work"/
# LIGGGHTS' default deck reads drum.stl (9728 triangles), made by gen_case.py.
(cd "$work" && cp "$PEERS"/gen_case.py . && /usr/bin/python3 gen_case.py >/dev/null)
MPI="mpirun --allow-run-as-root -np 2 --bind-to core"
run_peer() {  # TAG NP CMD...
  local tag=$1 np=$2; shift 2
  echo "$(date +%T) $tag" >&2
  if [ "$np" = 1 ]; then
    (cd "$work" && /usr/bin/time -v -o "$OUT/$tag.time" "$@" -log "$OUT/$tag.log" > "$OUT/$tag.out" 2>&1)
  else
    (cd "$work" && /usr/bin/time -v -o "$OUT/$tag.time" $MPI "$@" -log "$OUT/$tag.log" > "$OUT/$tag.out" 2>&1)
  fi
}
run_pfw() {  # TAG THREADS
  echo "$(date +%T) $1" >&2
  (cd "$work" && /usr/bin/time -v -o "$OUT/$1.time" "$PFWHEEL" bench drum_benchmark_spun.yaml \
     --steps "$STEPS" --settle-steps 0 --threads "$2" --json > "$OUT/$1.json")
}
for r in $(seq 1 "$REPS"); do
  run_pfw pfwheel_t1_r$r 1
  run_peer lammps_np1_r$r 1 lmp -in in.lammps.bench -var nsteps "$STEPS"
  run_pfw pfwheel_t2_r$r 2
  run_peer lammps_np2_r$r 2 lmp -in in.lammps.bench -var nsteps "$STEPS"
  run_peer liggghts_np2_r$r 2 liggghts -in in.liggghts.bench -var nsteps "$STEPS"
done
/usr/bin/python3 "$root"/tests/perf/summarize_peer_bench.py "$OUT" "$STEPS"
