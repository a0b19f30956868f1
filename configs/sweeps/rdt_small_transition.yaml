# The reduced wheel's drop test (configs/rdt/small.yaml, 90 % fill, Earth) at ten speeds from 0 to
# 131 rpm, one drop each: Fr = omega^2 R / g = 0, 0.10, 0.20, 0.35, 0.49, 0.66, 0.99, 1.48, 2.58 and
# 5.85 (R = 0.3048 m; Davis' speed 54.2 rpm). The input of the drop-test estimator of the critical
# speed (a smooth step of zeta in Fr, postproc/critical_speed.py; docs/critical_speed.md), which
# needs at least 5 drops per fill and gravity; 0, 44, 87 and 131 rpm are the thesis's speeds.
# About 6 minutes on 2 cores:
#   pfwheel sweep configs/sweeps/rdt_small_transition.yaml --jobs 2 --out out/rdt_small_transition
#   /usr/bin/python3 postproc/critical_speed.py out/rdt_small_transition
base: ../rdt/small.yaml
threads_per_point: 1
grid:
  wheel_test.rpm: [0, 17, 24, 32, 38, 44, 54, 66, 87, 131]
