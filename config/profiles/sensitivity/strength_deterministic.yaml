# Sensitivity alternative (docs/sensitivity.md): the other reading of the paper's strengths.
# Eq. 2 read literally gives every 5 mm sphere the strength q0 f(d)
# (crushing.deterministic); the paper's "37 % of the particles are not broken" reads as
# Weibull-distributed strengths, the default's. Both are the paper's, so this is a reading,
# not a departure. A crushing key: it reshears the default's specimens, and the unbreakable
# runs are the default's.
profile: default
reading: strength spread
claims: [C1, C2, C3, C4, C7, C14]
label: strengths q0·f(d) (eq. 2 literally)
description: >-
  Every original sphere with the strength q0 f(d) of eq. 2 read literally (no Weibull
  scatter), on the default profile's specimens and at its velocity.
cells:
  # C1, C2 and C7 read every breakable group at every stress.
  - groups: [q3.00, q3.75, q4.50, q5.00, q5.50]
overlay:
  crushing: {deterministic: true}
