# The paper's box and specimen (docs/spec.md §2.4): 88 x 88 x 56 mm, 5 mm spheres at porosity
# 0.455 (3,611 particles), axial stress 300 kPa, 17.6 mm of shear at the engine's default
# 50 mm/s, four times the paper profile's 12.5 mm/s (config/config.yaml; why: docs/shear.md,
# "Damping while shearing"). A stand-alone run for the measurements of docs/shear_results.md.
# Every other key takes its default (docs/shear.md); the result file echoes them all.
description: paper direct shear test, unbreakable, 300 kPa
seed: 1
axial_stress_kPa: 300
