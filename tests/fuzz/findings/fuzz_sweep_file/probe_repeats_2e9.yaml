base: tiny_drum.yaml
points:
  - time.duration_s: 0.1
repeats: 2000000000
