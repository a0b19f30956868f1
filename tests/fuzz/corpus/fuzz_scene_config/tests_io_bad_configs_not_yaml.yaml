# A minimal drum config with one defect (see tests/io/CMakeLists.txt).
time: {duration_s: 0.1}
materials:
  - {name: pp, density_kg_per_m3: 900, youngs_modulus_pa: 1.0e7, poisson_ratio: 0.3, restitution: 0.6, sliding_friction: 0.4}
particles: {material: pp, radius_m: 0.00635, count: 100
walls:
  - {name: drum, kind: cylinder, material: pp, radius_m: 0.15, length_m: 0.1, motion: {rpm: 131}}
  - {name: end_lo, kind: disc, material: pp, point_m: [0, 0, -0.05], normal: [0, 0, 1], disc_radius_m: 0.15, motion: {rpm: 131}}
