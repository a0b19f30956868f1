# A tiny sweep for the tests: 2 x 2 grid points and one single point, each a
# 0.3 s run of a 400-sphere drum.
base: tiny_drum.yaml
grid:
  walls[0].motion.rpm: [60, 131]
  gravity_mps2: [[0, -9.81, 0], [0, -1.62, 0]]
points:
  - walls[0].motion.rpm: 90
    time.duration_s: 0.2
threads_per_point: 1
