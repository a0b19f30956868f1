# Hand-written seed: a scene base, points only, a quoted value and a nested key.
base: tiny_drum.yaml
points:
  - walls[0].motion.rpm: 90
    time.duration_s: 0.2
  - walls[1].motion: {rpm: 60, axis: [0, 0, 1]}
  - time.seed: 5
    particles.count: "400"
  - output.checkpoint_every_s: 0.1
