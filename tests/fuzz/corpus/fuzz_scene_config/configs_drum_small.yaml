# A small, quick drum for tests and trials: 2,000 spheres of the benchmark's
# size and material in a drum of R = 0.15 m, L = 0.1 m at 131 rpm, with the
# Tsuji damping (the default).
time:
  duration_s: 0.5
  step_s: 0                # 0: rayleigh_fraction * Rayleigh time
  rayleigh_fraction: 0.15
  seed: 1
gravity_mps2: [0, -9.81, 0]
contact:
  normal_damping: tsuji
  rolling: none
materials:
  - name: pp
    density_kg_per_m3: 900
    youngs_modulus_pa: 1.0e7
    poisson_ratio: 0.3
    restitution: 0.6
    sliding_friction: 0.4
    rolling_friction: 0.0
particles:
  material: pp
  radius_m: 0.00635
  count: 2000
  fill: lattice
  lattice_spacing_m: 0.0135
  lattice_jitter_m: 0.0002
  initial_solid_body_rotation: true
walls:
  - name: drum
    kind: cylinder
    material: pp
    point_m: [0, 0, 0]
    axis: [0, 0, 1]
    radius_m: 0.15
    length_m: 0.1
    motion: {rpm: 131, axis_point_m: [0, 0, 0], axis: [0, 0, 1]}
  - name: end_lo
    kind: disc
    material: pp
    point_m: [0, 0, -0.05]
    normal: [0, 0, 1]
    disc_radius_m: 0.15
    motion: {rpm: 131, axis_point_m: [0, 0, 0], axis: [0, 0, 1]}
  - name: end_hi
    kind: disc
    material: pp
    point_m: [0, 0, 0.05]
    normal: [0, 0, -1]
    disc_radius_m: 0.15
    motion: {rpm: 131, axis_point_m: [0, 0, 0], axis: [0, 0, 1]}
neighbour:
  skin_m: 0.003175
  sort_every_builds: 10
output:
  series_every_steps: 100
  snapshot_every_steps: 2000
