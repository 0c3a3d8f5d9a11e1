# The paper's direct shear test (SPEC §2.4): 88 x 88 x 56 mm box, 5 mm spheres at
# porosity 0.455 (3,611 particles), axial stress 150 kPa, 17.6 mm of shear at 50 mm/s.
# Every other key takes its default (docs/shear.md); the result file echoes them all.
description: paper direct shear test, unbreakable, 150 kPa
seed: 1
axial_stress_kPa: 150
