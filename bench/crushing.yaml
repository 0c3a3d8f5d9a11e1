# Crushing benchmark (bench/crushing.sh): a small box at low strength, so that the
# fragments crush again (d_lim 1 mm, the paper's) in a cascade, the regime in which
# neighbour-list updates after crushes set the cost. Not a physical study: the rate and the
# short growth are chosen to start the cascade within a few thousand steps.
description: crushing benchmark, a cascade in a 60 x 60 x 40 mm box
seed: 11
axial_stress_kPa: 300
box: {width_mm: 60, height_mm: 40}
compression: {platen_velocity_mm_s: 1000, friction: 0.0}
consolidation: {ufr_target: 1.0e-2}
servo: {max_velocity_mm_s: 2000}
shear: {velocity_mm_s: 1000, displacement_mm: 1.5, local_damping: 0.7}
crushing: {unbreakable: false, q0_MPa: 2.0, growth_ms: 0.75}  # about 10,000 steps at dt 7.53e-8 s
output: {series_every_mm: 0.05, snapshots_mm: []}
run: {rebuild_every_steps: 2000, checkpoint_interval_s: 0}
