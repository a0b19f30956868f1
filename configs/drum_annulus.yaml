# The rigid annular drum that every DEM code can build (issue 14, item 6):
# the charge between an outer drum (R = 0.3048 m, the wheel's 24 in tread)
# and an inner rim (0.127 m, the wheel's 10 in rim) with the spheres outside
# it, in an axial slice of 4 diameters that is periodic along the axis (so no
# end walls shape the charge). walls[0] is the outer drum, walls[1] the inner
# rim; each turns at its own motion.rpm from its motion.start_s. The bed is
# poured as a lattice, settles with both walls at rest for settle time
# start_s, and is then started in rigid rotation with walls[0] (the peers'
# start of a spun drum); the charge is measured over whole revolutions after
# a spin-up (charge_measures). Materials: the peers' benchmark polypropylene
# (E softened to 1e7 Pa as in their decks, e = 0.6, mu = 0.4), so the same
# case runs in LAMMPS and LIGGGHTS at the same step.
#
# The bed: particles.count. The annulus holds at most 6,502 spheres of
# 12.7 mm at the packing of a bed poured and settled in it (solid fraction
# 0.569 +- 0.018, measured with configs/drum_annulus_pack.yaml and
# postproc/drum_packing.py: docs/critical_speed.md, "The annular drum");
# 3,251 is a 50 % fill.
# Davis' critical speed sqrt(g / R) is 54.2 rpm on Earth; 131 rpm is Fr 5.9.
time:
  duration_s: 6.0          # settle 0.5 s + 5 + 5 revolutions at 131 rpm (4.58 s); longer at lower rpm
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
  count: 3251              # 50 % of the measured maximum pack (6,502)
  fill: lattice
  lattice_spacing_m: 0.0127   # touching sites: 4 layers across the 4-diameter period
  lattice_jitter_m: 0.0
  initial_solid_body_rotation: true   # given when walls[0] starts (its motion.start_s)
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
    motion: {rpm: 131, start_s: 0.5, axis_point_m: [0, 0, 0], axis: [0, 0, 1]}
  - name: rim              # walls[1]: the inner rim, spheres outside it
    kind: cylinder
    facing: outward
    material: pp
    point_m: [0, 0, 0]
    axis: [0, 0, 1]
    radius_m: 0.127
    length_m: 0
    motion: {rpm: 131, start_s: 0.5, axis_point_m: [0, 0, 0], axis: [0, 0, 1]}
charge_measures:
  spin_up_revolutions: 5   # after walls[0]'s start
  revolutions: 5           # the measuring window
  sample_deg: 5
neighbour:
  skin_m: 0.003175         # the decks' 0.25 d
  sort_every_builds: 10
output:
  series_every_steps: 200
  snapshot_every_steps: 4000
