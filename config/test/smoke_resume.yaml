# Smoke test: about 450 spheres of 5 mm in a half-scale box (44 x 44 x 28 mm), a short
# shear. Only the sizes and lengths differ from the paper's run; every physical default stays.
description: smoke test, half-scale box (checkpoint at every chance, for the resume test)
seed: 7
axial_stress_kPa: 150
box:
  width_mm: 44
  height_mm: 28
shear:
  displacement_mm: 0.5
output:
  series_every_mm: 0.05
  snapshots_mm: [0, 0.25, 0.5]
run:
  rebuild_every_steps: 2000
  checkpoint_interval_s: 0
