# Sensitivity alternative (docs/sensitivity.md): the children grow over 13.5 ms instead of
# 4.5 ms, three times longer. The crushed count has converged between the two, the weak
# group's strength has not (q0 = 3.0 MPa peak 0.446 against 0.516, -8.2 se; docs/protocol.md
# section 5). A crushing key: the unbreakable runs are the default's.
profile: default
departure: growth
label: growth 13.5 ms
description: >-
  Children growing over 13.5 ms, on the default profile's specimens and at its velocity.
cells:
  # C5, C6 and C9 read every group at every stress.
  - {}
overlay:
  crushing: {growth_ms: 13.5}
