# bench/crushing.yaml for binaries before the growth duration and the smooth start
# (e.g. 1e56458, issue 18's reference): growth in steps, 10,000 at that binary's dt of
# 7.53e-8 s = bench/crushing.yaml's 0.75 ms; the full velocity from the first step.
description: crushing benchmark, a cascade in a 60 x 60 x 40 mm box
seed: 11
axial_stress_kPa: 300
box: {width_mm: 60, height_mm: 40}
compression: {platen_velocity_mm_s: 1000, friction: 0.0}
consolidation: {ufr_target: 1.0e-2}
servo: {max_velocity_mm_s: 2000}
shear: {velocity_mm_s: 1000, displacement_mm: 1.5, local_damping: 0.7}
crushing: {unbreakable: false, q0_MPa: 2.0, growth_steps: 10000}
output: {series_every_mm: 0.05, snapshots_mm: []}
run: {rebuild_every_steps: 2000, checkpoint_interval_s: 0}
