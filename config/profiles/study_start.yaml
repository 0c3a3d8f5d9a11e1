# Protocol study 2 (issue 16, docs/notebook/study_start.md), at the default profile's
# protocol (config/profiles/default.yaml: 1000 mm/s, stiffness x1, UFR 1e-2, only the
# originals crush, growth 3 ms) where the impulsive start was found: q0 = 5.5 MPa at
# 300 kPa, 3 seeds, the first 1 mm of shear with the 0.5 mm ramp (the `ensemble` table)
# and without it (variant start0), rows every 0.005 mm.
#   snakemake --cores 2 --configfile config/profiles/study_start.yaml -- protocol
profile: study_start
description: >-
  Protocol study 2, the start of shear at the default profile's protocol: q0 5.5 MPa at
  300 kPa, 3 seeds, 1 mm at 1000 mm/s with and without the 0.5 mm ramp.

main:
  groups: [q5.50]
  axial_stresses_kPa: [300]
  seeds: [1, 2, 3]
  run:
    compression: {platen_velocity_mm_s: 500}
    consolidation: {ufr_target: 1.0e-2}
    servo: {max_velocity_mm_s: 500}
    shear: {velocity_mm_s: 1000, local_damping: 0.7, displacement_mm: 1.0, ramp_mm: 0.5}
    output: {series_every_mm: 0.005, snapshots_mm: [0, 0.5, 1.0]}

crushing: {growth_ms: 3.0, d_lim_mm: 3.2}
variants:
  start0:
    shear: {ramp_mm: 0}
compare: [[start0, ensemble]]
threads: {prepare: 1, shear: 1, validation: 1}
validation: {enabled: false}
rate: {enabled: false}
scaling: {enabled: false}
seeds: {enabled: false}
vtk: {enabled: false}
