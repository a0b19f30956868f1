# Candidates for `pfwheel extend` (docs/extend.md): the carcass sized from its
# fill (carcass.sizing from_fill, docs/wheel.md), and the random placement it
# needs on a reduced wheel, alone, as the control that separates the two.
# Run on a reduced wheel of 3,000 spheres: 1,500 do not fit the sized carcass
# at 90 % (docs/wheel.md, "The carcass sized from its fill"):
#   sed 's/max_count: 1500/max_count: 3000/' configs/rdt/small.yaml > small3000.yaml
#   pfwheel extend small3000.yaml --candidates configs/candidates/carcass_from_fill.yaml \
#       --seeds 2 --drops 2 --jobs 2 --out out/extend_from_fill
- name: random_placement
  set: [fill.placement=random]
- name: carcass_from_fill
  set: [carcass.sizing=from_fill, fill.placement=random]
