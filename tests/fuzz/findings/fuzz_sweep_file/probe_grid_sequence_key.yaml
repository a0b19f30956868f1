base: tiny_drum.yaml
grid:
  [a, b]: [1]
