# Hand-written seed (docs/sweeps.md): a drop-test base one folder up, a grid,
# points, repeats and the Slurm resources.
base: ../rdt/small.yaml
grid:
  fill.fill_pct: [80, 90]
  wheel_test.rpm: [0, 44]
points:
  - {fill.fill_pct: 100, gravity_mps2: [0, -1.62, 0]}
  - {materials[0].restitution: 0.5, carcass.model: rigid}
repeats: 2
threads_per_point: 1
slurm: {partition: debug, time_limit: "02:00:00", mem_mb: 2000, extra_args: ["--qos=long"]}
