# A small specimen (259 spheres of 5 mm, 36 x 36 x 24 mm) whose compression jams above H
# at several MPa: when consolidation starts, the platen lifts clear of it and must come back
# without ringing (docs/shear.md, "Servo"). Seed 2 of the smoke profile's 150 kPa specimen.
description: servo re-contact after a jammed compression
seed: 2
axial_stress_kPa: 150
box: {width_mm: 36, height_mm: 24}
specimen: {diameter_mm: 5.0, porosity: 0.455}
compression: {friction: 0.0, platen_velocity_mm_s: 1000}
consolidation: {ufr_target: 0.0001, max_steps: 1000000}
servo: {max_velocity_mm_s: 2000}
shear: {displacement_mm: 2.0, velocity_mm_s: 1000}
output: {series_every_mm: 0.02, snapshots_mm: [0, 1.0, 2.0]}
run: {rebuild_every_steps: 2000}
