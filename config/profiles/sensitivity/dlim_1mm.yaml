# Sensitivity alternative (docs/sensitivity.md): the paper's d_lim of 1 mm, so that the
# fragments crush again (four generations) instead of only the originals. A crushing key:
# it reshears the default profile's specimens.
profile: default
departure: d_lim
label: d_lim 1 mm
description: >-
  Fragments crush again down to 1 mm (the paper's d_lim), on the default profile's specimens
  and at its velocity.
cells:
  # C3 reads q0 = 5.0 and 5.5 MPa at every stress.
  - groups: [q5.00, q5.50]
  # C4 reads q0 = 3.0 MPa at 250 and 300 kPa, where "crushed twice" becomes evaluable: the
  # cells the cascade measurement at q0 = 3.0 MPa needs too (docs/sensitivity.md).
  - groups: [q3.00]
    axial_stresses_kPa: [250, 300]
overlay:
  crushing: {d_lim_mm: 1.0}
