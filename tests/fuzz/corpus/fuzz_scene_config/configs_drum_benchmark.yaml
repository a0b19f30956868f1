# The peers' DEM performance case (/work/shared/peers/README.md): 20,000
# spheres (d = 12.7 mm) in a closed drum turning at 131 rpm about z, gravity
# along -y. Materials and step as the LAMMPS/LIGGGHTS decks; the fill is the
# jittered lattice of gen_case.py, started in solid-body rotation (the peers'
# prep gives every particle omega x r and spin omega before the timed run).
time:
  duration_s: 0.5          # the peers time 10,000 steps = 0.5 s
  step_s: 5.0e-5           # the decks' dt (0.15 T_R = 4.95e-5 s for E = 1e7)
  seed: 12345              # gen_case.py's random.seed
gravity_mps2: [0, -9.81, 0]
contact:
  normal_damping: tsuji    # the decks: damping tsuji
  rolling: none
materials:
  - name: pp
    density_kg_per_m3: 900
    youngs_modulus_pa: 1.0e7    # softened, as the decks (real pp ~1.5e9)
    poisson_ratio: 0.3
    restitution: 0.6
    sliding_friction: 0.4
    rolling_friction: 0.0
particles:
  material: pp
  radius_m: 0.00635
  count: 20000
  fill: lattice
  lattice_spacing_m: 0.0135     # gen_case.py A (0.8 mm gaps)
  lattice_jitter_m: 0.0002      # gen_case.py JIT
  initial_solid_body_rotation: true
walls:
  - name: drum
    kind: cylinder
    material: pp
    point_m: [0, 0, 0]
    axis: [0, 0, 1]
    radius_m: 0.3048
    length_m: 0.27
    motion: {rpm: 131, axis_point_m: [0, 0, 0], axis: [0, 0, 1]}
  - name: end_lo
    kind: disc
    material: pp
    point_m: [0, 0, -0.135]
    normal: [0, 0, 1]
    disc_radius_m: 0.3048
    motion: {rpm: 131, axis_point_m: [0, 0, 0], axis: [0, 0, 1]}
  - name: end_hi
    kind: disc
    material: pp
    point_m: [0, 0, 0.135]
    normal: [0, 0, -1]
    disc_radius_m: 0.3048
    motion: {rpm: 131, axis_point_m: [0, 0, 0], axis: [0, 0, 1]}
neighbour:
  skin_m: 0.003175         # the decks: 0.25 d
  sort_every_builds: 10
output:
  series_every_steps: 100
  snapshot_every_steps: 2000
