- name: stiff_spheres
  set: ["materials[0].youngs_modulus_pa=4.0e7"]
- name: lossy_spheres
  set: ["materials[0].restitution=0.2"]
- name: rolling_resistance
  set: [contact.rolling=epsd, "materials[0].rolling_friction=0.1"]
- name: rigid_carcass
  set: [carcass.model=rigid]
