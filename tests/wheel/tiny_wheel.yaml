# A tiny wheel for tests of the model-extension machinery (pfwheel extend,
# tests/cli/test_extend.py, tests/wheel/hidden_effect.py): configs/rdt/small.yaml
# with 200 spheres (50 % of max_count 400, r = 23.8 mm), a 16 x 6 carcass mesh
# and a short hold: one drop in a few seconds on one core. Its numbers are
# not the wheel's: it is the smallest drop that goes through the whole
# sequence and the identification, so that tests can run many of them.
# Materials. The spheres are the benchmark case's softened polypropylene
# (E 1e7 Pa instead of ~1.5 GPa: docs/benchmarks.md, docs/wheel.md for what
# the real modulus changes). The chainmail is stainless steel. The rim's and
# the pad's moduli are softened to 1e8 Pa (aluminium 69 GPa, HDPE 0.8 GPa):
# the chainmail's light nodes on those contacts would otherwise need a 4-8x
# smaller step (pfwheel prints the limit); sphere contacts barely change
# (E* is set by the soft spheres). Restitution and friction of steel, rim
# and HDPE: ASSUMED typical values.
materials:
  - {name: pp, density_kg_per_m3: 900, youngs_modulus_pa: 1.0e7, poisson_ratio: 0.3, restitution: 0.6, sliding_friction: 0.4}
  - {name: steel, density_kg_per_m3: 7900, youngs_modulus_pa: 1.93e11, poisson_ratio: 0.3, restitution: 0.6, sliding_friction: 0.3}
  - {name: aluminium, density_kg_per_m3: 2700, youngs_modulus_pa: 1.0e8, poisson_ratio: 0.33, restitution: 0.6, sliding_friction: 0.3}
  - {name: hdpe, density_kg_per_m3: 950, youngs_modulus_pa: 1.0e8, poisson_ratio: 0.46, restitution: 0.5, sliding_friction: 0.3}
gravity_mps2: [0, -9.81, 0]
time:
  step_s: 0                     # 0: rayleigh_fraction x the spheres' Rayleigh time (or the carcass's limit)
  rayleigh_fraction: 0.075
  seed: 1
carcass:
  model: chainmail              # rigid: the baseline of a mill code
  material: steel
  outer_radius_m: 0.3048        # 24 in
  bead_half_width_m: 0.1016     # ASSUMED (8 in between the beads)
  segments_around: 16
  segments_meridian: 6
  areal_density_kg_per_m2: 5.0  # ASSUMED
  link_law: ring_geometry       # the rings' own stiffness, solved implicitly (docs/wheel.md); step_limited: the old numerical one
  ring_inner_diameter_m: 0.004  # 4 mm rings (thesis)
  ring_wire_diameter_m: 0.0008  # ASSUMED: the gauge that weighs 5 kg/m^2 in a 4-in-1 weave
  link_stiffness_n_per_m: 0     # step_limited only; 0: the stiffest stable at the step
  link_relaxation_time_s: 1.0e-5 # Kelvin-Voigt: each link's dashpot is its stiffness x this, ASSUMED
  node_contact_radius_m: 0.002
rim: {radius_m: 0.127, material: aluminium}
fill:
  material: pp
  fill_pct: 50
  max_count: 400
  sphere_radius_m: 0.00635      # 0.5 in at max_count 21053
pad: {material: hdpe}
rig:                            # every figure ASSUMED: src/rig/rig.hpp, docs/rig.md
  pivot_m: [-0.3698300150068948, -0.1524, 0]  # a 0.40 m arm, horizontal at touch-down
  accelerometer_fraction: 0.79202       # 1 / 1.2626 (thesis, App. A)
  arm_mass_kg: 3.0
  arm_inertia_kgm2: 0.04
  arm_com_fraction: 0.5
  hub_mass_kg: 12.5
  hub_inertia_kgm2: 0.12
  motor_max_torque_nm: 500
wheel_test:
  mode: drop                    # drop: the rolling drop test; spin: the hold, then the charge measured (no drop)
  rpm: 131
  drop_height_m: 0.1524         # 6 in
  spin_min_s: 0.3
  spin_max_s: 0.6
  steady_tolerance: 0.05
  after_impact_s: 2.05           # the 2 s identification window and a margin for its impact detection
  max_fall_s: 1.0
  sample_rate_hz: 500
  anti_alias_order: 4
  anti_alias_cutoff_hz: 100
  radius_probe_angles_deg: [-90, 0, 90, 180]
  charge_revolutions: 5         # spin runs: whole revolutions measured after the hold
  charge_sample_deg: 5
neighbour:
  skin_m: 0                     # 0: a quarter of the sphere diameter
output:
  series_every_steps: 50
  snapshot_every_steps: 2000
