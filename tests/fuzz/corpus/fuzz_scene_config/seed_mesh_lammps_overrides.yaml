# Hand-written seed: a lammps_data fill, a mesh wall and --set overrides (the
# harness passes each "#--set " line as an override).
#--set walls[0].motion.rpm=44
#--set gravity_mps2=[0,-1.62,0]
#--set time.seed=7
#--set output.checkpoint_every_s=0.01
time: {duration_s: 0.1, step_s: 1.0e-5}
gravity_mps2: [0, -9.81, 0]
contact: {normal_damping: tsuji, rolling: epsd, tangential_damping_factor: 1}
materials:
  - {name: pp, density_kg_per_m3: 900, youngs_modulus_pa: 1.0e7, poisson_ratio: 0.3, restitution: 0.6, sliding_friction: 0.4, rolling_friction: 0.1}
  - {name: steel, density_kg_per_m3: 7900, youngs_modulus_pa: 2.0e11, poisson_ratio: 0.3, restitution: 0.6, sliding_friction: 0.3}
particles: {material: pp, fill: lammps_data, data_file: state.data}
walls:
  - {name: shell, kind: mesh, material: steel, mesh_file: mesh.stl, mesh_scale: 0.001, motion: {rpm: 10, axis_point_m: [0, 0, 0], axis: [0, 0, 1]}}
  - {kind: plane, material: steel, point_m: [0, -0.2, 0], normal: [0, 1, 0]}
  - {kind: cylinder, material: steel, point_m: [0, 0, 0], axis: [0, 0, 1], radius_m: 0.15, length_m: 0}
neighbour: {skin_m: 0.001, sort_every_builds: 5, adaptive_skin: true}
output: {series_every_steps: 10, snapshot_every_steps: 0, checkpoint_every_s: 0}
