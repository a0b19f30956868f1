# Hand-written seed: anchors, aliases, a merge key and tags.
time: &t {duration_s: !!float 0.1, seed: 3}
materials:
  - &m {name: pp, density_kg_per_m3: 900, youngs_modulus_pa: 1.0e7, poisson_ratio: 0.3, restitution: 0.6, sliding_friction: 0.4}
particles: {material: pp, radius_m: 0.00635, count: 100, initial_solid_body_rotation: false}
walls:
  - {name: drum, kind: cylinder, material: pp, radius_m: 0.15, length_m: 0.1, motion: &mo {rpm: 131}}
  - {<<: *mo, name: lid, kind: disc, material: pp, point_m: [0, 0, 0.05], normal: [0, 0, -1], disc_radius_m: 0.15}
