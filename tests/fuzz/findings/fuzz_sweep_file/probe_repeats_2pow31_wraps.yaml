base: tiny_drum.yaml
repeats: 2147483648
points:
  - time.duration_s: 0.1
