# Default profile: what `bash scripts/run.sh main` runs. Every figure and the claims at the
# paper's geometry (88 x 88 x 56 mm, 3,611 spheres, the full 6 x 4 matrix, 17.6 mm of shear)
# in under 2 hours on 2 cores. To get there it departs from the paper profile in three
# declared ways (docs/workflow.md has the measurements behind them):
#   - shear velocity 1000 mm/s instead of 50 (20x; inertial number about 1e-2 instead of
#     <= 6e-4: faster than quasi-static, stated on every figure caption and the index);
#   - consolidation to an unbalanced-force ratio of 1e-2 instead of 1e-5, after a 4x faster
#     frictionless compaction (the specimen is still creeping slightly when shear starts);
#   - a smaller validation box (300 x 300 x 180 mm, about 2,900 particles instead of 14,000)
#     sheared 50 mm at 500 mm/s.
#   snakemake --cores 2 --configfile config/profiles/default.yaml
profile: default
description: >-
  Default profile: the paper's box and matrix (88 x 88 x 56 mm, 3,611 spheres, 6 groups x 4
  axial stresses, 17.6 mm) sheared at 1000 mm/s (20x the paper profile's 50 mm/s; inertial
  number about 1e-2) from specimens consolidated to UFR 1e-2 (paper: 1e-5); validation box
  300 x 300 x 180 mm (paper: 500 x 500 x 300) at 500 mm/s.

main:
  run:
    compression: {platen_velocity_mm_s: 2000}
    consolidation: {ufr_target: 1.0e-2}
    servo: {max_velocity_mm_s: 2000}
    shear: {velocity_mm_s: 1000}

validation:
  run:
    box: {width_mm: 300, height_mm: 180}
    compression: {platen_velocity_mm_s: 2000}
    consolidation: {ufr_target: 1.0e-2}
    servo: {max_velocity_mm_s: 2000}
    shear: {velocity_mm_s: 500}

threads: {prepare: 1, shear: 1, validation: 1}

# rate and scaling as in the paper profile (around the default velocity); seed scatter at
# 150 kPa only.
seeds: {axial_stresses_kPa: [150]}
vtk: {kinds: [main]}
