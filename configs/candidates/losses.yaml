# Candidates for `pfwheel extend` (docs/extend.md): losses that the measured
# wheel's heavy damping at rest (zeta 0.8-0.9 at 0-87 rpm) may need and the
# simulated one lacks (docs/validation.md, "The carcass sized from its fill").
# Run on the 3,000-sphere wheel of carcass_from_fill.yaml, the 90 % rows:
#   sed 's/max_count: 1500/max_count: 3000/' configs/rdt/small.yaml > small3000.yaml
#   grep -E '^wheel|^iRings,90,' configs/measured/rdt_parameters.csv > measured90.csv
#   pfwheel extend small3000.yaml --candidates configs/candidates/losses.yaml \
#       --measured measured90.csv --seeds 2 --drops 2 --jobs 2 --out out/extend_losses
- name: lossy_spheres                 # ASSUMED: a restitution of 0.2 between spheres (0.6 in the configs)
  set: ["materials[0].restitution=0.2"]
- name: lossy_mail                    # ASSUMED: the links' Kelvin-Voigt relaxation 1 ms (10 us in the configs): each taut link overdamped, ratio about 10
  set: [carcass.link_relaxation_time_s=1.0e-3]
