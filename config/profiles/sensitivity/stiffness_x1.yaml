# Sensitivity alternative (docs/sensitivity.md): stiffness x 0.1 undone. The paper's kn
# (contact.stiffness_scale 1) on specimens prepared at x 1: the engine refuses to shear a
# specimen stiffer than it was prepared, so these are its own prepares.
# Sheared at 100 mm/s at 250 kPa and the same inertial number at the other stresses
# (77.5 / 89.4 / 100 / 109.5 mm/s): the profile's 200 mm/s is quasi-static at x 0.1, not at
# x 1. At 100 mm/s, x 1's breakable crushing passes the ensemble test against 50 mm/s
# (q0 = 5.5 MPa by 8.8 mm, 7.65 against 7.30 %, +0.6 se, three seeds a side), while the
# unbreakable stress histories still load the originals about 5 % harder than at 25-50 mm/s
# (Weibull expectation at q0 = 5.5 MPa 15.4 against 14.4 %, -3.3 se): docs/protocol.md
# section 5, docs/protocol/study_stiffness/. The children grow over the profile's 4.5 ms:
# only the stiffness changes.
profile: default
departure: stiffness
label: stiffness × 1 (100 mm/s)
description: >-
  The paper's contact stiffness (x 1) on specimens prepared at x 1, sheared at 100 mm/s at
  250 kPa (the same inertial number elsewhere), where x 1's crushing is at its quasi-static
  level within the ensemble test; everything else the default profile's.
cells:
  # C3 reads q0 = 5.0 and 5.5 MPa at every stress, C14 q0 = 5.5 MPa at 150 and 200 kPa.
  - groups: [q5.00, q5.50]
  # C4 reads q0 = 3.0 MPa at 250 and 300 kPa. The other claims this departure touches (C1,
  # C2, C5, C7, C8) read the whole matrix: about eleven more core-hours, left to a cheaper
  # engine (docs/sensitivity.md, "Budget").
  - groups: [q3.00]
    axial_stresses_kPa: [250, 300]
overlay:
  main:
    run:
      contact: {stiffness_scale: 1.0}
      shear: {velocity_mm_s: 100}
