# Sensitivity alternative (docs/sensitivity.md): the paper's local damping, 0.7 everywhere,
# instead of none in the bulk and 0.7 on the crushing zone. A shear-stage change: it
# reshears the default profile's specimens. At 200 mm/s: bulk damping makes the height
# change rate dependent (about 0.7 alpha mm per doubling of the velocity, docs/protocol.md
# section 5), which this alternative keeps, as the paper's damping at this rate would.
profile: default
departure: damping
label: local damping 0.7 everywhere
description: >-
  Local damping 0.7 on every particle in the shear stage (the paper's), on the default
  profile's specimens and at its velocity.
cells:
  # C5, C10, C12 and C13 read every group at every stress (C11 two of the groups).
  - {}
overlay:
  main:
    run:
      shear: {local_damping: 0.7, crush_damping: 0.7}
