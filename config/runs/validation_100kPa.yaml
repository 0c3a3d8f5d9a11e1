# The large validation test (docs/spec.md §1, paper §2.1.2): 500 x 500 x 300 mm box, graded
# granite 10-45 mm (the [decided] sieve table of docs/spec.md §1, Gaussian inside each interval),
# porosity 0.46, axial stress 100 kPa, 50 mm of shear.
description: large direct shear validation test, 100 kPa
seed: 1
axial_stress_kPa: 100
box:
  width_mm: 500
  height_mm: 300
specimen:
  porosity: 0.46
  density_kg_m3: 2680     # granite, relative density 2.68 [paper]
  gradation:
    - {size_mm: 45,   percent_passing: 100}
    - {size_mm: 40,   percent_passing: 90}
    - {size_mm: 31.5, percent_passing: 70}
    - {size_mm: 25,   percent_passing: 52}
    - {size_mm: 20,   percent_passing: 38}
    - {size_mm: 16,   percent_passing: 25}
    - {size_mm: 12.5, percent_passing: 12}
    - {size_mm: 10,   percent_passing: 0}
shear:
  displacement_mm: 50
output:
  series_every_mm: 0.25
  snapshots_mm: [0, 25, 50]
# Compaction friction: the engine default 0.25 (docs/shear_results.md, "The validation specimen").
