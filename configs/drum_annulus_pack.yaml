# The annular drum of configs/drum_annulus.yaml at rest, filled with more
# spheres than a half fill and settled: the bed whose solid fraction
# postproc/drum_packing.py measures, which gives the drum's maximum pack (the
# count at which the annulus would be full at that packing; the drum's fills
# are fractions of it). Everything but the count, the time and the walls'
# motion as in drum_annulus.yaml.
time:
  duration_s: 1.5          # poured and settled (kinetic energy ~1e-8 J at the end)
  step_s: 5.0e-5           # the peers' step (0.15 T_R for E = 1e7)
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
  count: 5400              # more than the settled bed leaves room for below the probe region
  fill: lattice
  lattice_spacing_m: 0.0127   # touching sites: 4 layers across the 4-diameter period
  lattice_jitter_m: 0.0
  initial_solid_body_rotation: false
periodic:
  axis: z
  min_m: -0.0254           # 4 diameters: -2 d .. 2 d
  max_m: 0.0254
walls:
  - name: drum             # walls[0]: the outer drum, the vessel of the charge measures
    kind: cylinder
    material: pp
    point_m: [0, 0, 0]
    axis: [0, 0, 1]
    radius_m: 0.3048
    length_m: 0            # infinite along the periodic axis
    motion: {rpm: 0, start_s: 0.0, axis_point_m: [0, 0, 0], axis: [0, 0, 1]}
  - name: rim              # walls[1]: the inner rim, spheres outside it
    kind: cylinder
    facing: outward
    material: pp
    point_m: [0, 0, 0]
    axis: [0, 0, 1]
    radius_m: 0.127
    length_m: 0
    motion: {rpm: 0, start_s: 0.0, axis_point_m: [0, 0, 0], axis: [0, 0, 1]}
neighbour:
  skin_m: 0.003175         # the decks' 0.25 d
  sort_every_builds: 10
output:
  series_every_steps: 200
  snapshot_every_steps: 4000
