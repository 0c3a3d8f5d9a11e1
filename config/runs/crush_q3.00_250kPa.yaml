# The paper's box and specimen with crushing (docs/spec.md §2.2–2.4): 88 x 88 x 56 mm, 3,611
# spheres of 5 mm, axial stress 250 kPa, q0 = 3.00 MPa, 17.6 mm of shear at the engine's default
# 50 mm/s, four times the paper profile's 12.5 mm/s (config/config.yaml). A stand-alone run for
# the measurements of docs/crushing_results.md.
# Shears the state prepared from shear_250kPa.yaml (same prepare keys): every other key,
# including the crushing defaults (m = 3.3, d0 = 3 mm, d_lim = 1 mm), is as in docs/shear.md.
description: paper direct shear test, breakable q0 = 3.00 MPa, 250 kPa
seed: 1
axial_stress_kPa: 250
crushing:
  unbreakable: false
  q0_MPa: 3.00
