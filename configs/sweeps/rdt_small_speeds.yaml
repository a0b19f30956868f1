# The reduced wheel (configs/rdt/small.yaml: 90 % of its carcass, 1,350
# spheres of 15.3 mm radius) at the thesis's four speeds, each an ensemble
# of 5 drops from one spun-up state: the input of `pfwheel compare`
# (docs/compare.md). 2.5-4 minutes a point on one core (2026-12-20).
#   pfwheel sweep configs/sweeps/rdt_small_speeds.yaml --out OUT --jobs 2 --threads 1
#   pfwheel compare OUT
base: ../rdt/small.yaml
grid:
  wheel_test.rpm: [0, 44, 87, 131]
  wheel_test.ensemble_drops: [5]
