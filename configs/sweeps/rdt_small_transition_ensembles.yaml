# The drop-test estimator's input with ensembles: configs/rdt/small.yaml (90 % fill, Earth) at the
# ten speeds of rdt_small_transition.yaml, each an ensemble of 5 drops released from one spun-up
# state at five wheel phases (wheel_test.ensemble_drops; docs/wheel.md). postproc/critical_speed.py
# fits the step to every drop the PIA certifies, not to the ensembles' means.
#   pfwheel sweep configs/sweeps/rdt_small_transition_ensembles.yaml --jobs 2 --out out/rdt_small_ens
#   /usr/bin/python3 postproc/critical_speed.py out/rdt_small_ens
base: ../rdt/small.yaml
threads_per_point: 1
grid:
  wheel_test.rpm: [0, 17, 24, 32, 38, 44, 54, 66, 87, 131]
  wheel_test.ensemble_drops: [5]
