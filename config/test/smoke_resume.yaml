# Smoke test with crushing: about 450 spheres of 5 mm in a half-scale box (44 x 44 x 28 mm),
# a short shear with weak particles (q0 = 1.5 MPa: crushes from the start) and a short growth
# ramp, so that children are growing at the checkpoints. Used by the resume test (kill,
# resume on another thread count, compare bytes): it covers the crush-event table, the
# growing children and the thread independence of crushing.
description: smoke test with crushing, half-scale box (checkpoint at every chance)
seed: 7
axial_stress_kPa: 150
box:
  width_mm: 44
  height_mm: 28
shear:
  displacement_mm: 0.2
crushing:
  unbreakable: false
  q0_MPa: 1.5
  growth_ms: 1.5          # about 20,000 steps at this specimen's dt (7.53e-8 s)
output:
  series_every_mm: 0.02
  snapshots_mm: [0, 0.1, 0.2]
run:
  rebuild_every_steps: 2000
  checkpoint_interval_s: 0
