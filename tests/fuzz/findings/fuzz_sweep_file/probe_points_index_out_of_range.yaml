base: tiny_drum.yaml
points:
  - walls[99999999999999999999].motion.rpm: 1
