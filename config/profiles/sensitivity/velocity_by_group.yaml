# Sensitivity alternative (docs/sensitivity.md): the weakest group at 100 mm/s (at 250 kPa,
# the same inertial number elsewhere), the other groups at the default's 200 mm/s. Only
# q0 = 3.0 MPa fails the rate test at 200 mm/s (peak 0.446 against 0.473 at 100 mm/s,
# -3.4 se), and from 100 mm/s on its strength no longer depends on the rate (+0.6 se against
# 50 mm/s) nor on the growth (-1.1 se against 13.5 ms); its height change still does
# (docs/protocol.md section 5). A shear-stage key: it reshears the default's specimens.
profile: default
departure: rate
label: q0 = 3.0 MPa at 100 mm/s
description: >-
  q0 = 3.0 MPa sheared at 100 mm/s at 250 kPa (main.shear_by_group), on the default
  profile's specimens; every other group as the default.
cells:
  # C6 and C10 read every group at every stress; only q0 = 3.0 MPa's runs change.
  - groups: [q3.00]
overlay:
  main:
    shear_by_group:
      q3.00: {velocity_mm_s: 100}
