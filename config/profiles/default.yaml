# Default profile: what `bash scripts/run.sh main` runs. Every figure and the claims at the
# paper's geometry (88 x 88 x 56 mm, 3,611 spheres, the full 6 x 4 matrix, 17.6 mm of shear)
# in about 1.5-2 hours on 2 free cores. To get there it departs from the paper profile in
# declared ways (docs/workflow.md has the measurements behind them):
#   - shear velocity 500 mm/s instead of 50 (10x; inertial number about 6e-3 instead of
#     <= 6e-4): NOT quasi-static. Measured at 150 kPa with the shear stage's box-halves
#     damping frame: tau/sigma at 2 mm is 1.17 at 500 mm/s, 0.98 at 250, 0.86 at 125, and
#     0.73 at 50 and 25 mm/s on the paper profile's specimen (docs/shear.md, "Damping while
#     shearing"); the captions and the index give each run's velocity and inertial number;
#   - consolidation to an unbalanced-force ratio of 1e-2 instead of 1e-5, after a 4x faster
#     frictionless compaction (898,200 steps instead of ~4.4 million);
#   - a smaller validation box (300 x 300 x 180 mm instead of 500 x 500 x 300) at 500 mm/s;
#   - of the issue-6 studies only the rate series (unbreakable, 250/500/1000 mm/s); the
#     inertial-mass-scaling pair and the seed scatter run in the paper profile.
#   snakemake --cores 2 --configfile config/profiles/default.yaml
profile: default
description: >-
  Default profile: the paper's box and matrix (88 x 88 x 56 mm, 3,611 spheres, 6 groups x 4
  axial stresses, 17.6 mm) sheared at 500 mm/s, 10x the paper profile's 50 mm/s (inertial
  number about 6e-3; not quasi-static: the measured shear stress is rate dependent at this
  velocity, see docs/shear.md "Damping while shearing"), from specimens consolidated to UFR
  1e-2 (paper: 1e-5); validation box 300 x 300 x 180 mm (paper: 500 x 500 x 300) at 500
  mm/s. At this velocity the crushed counts are set by the children's growth duration, not
  by the crushing criterion (docs/crushing_results.md): a pipeline preview, not a result.

main:
  run:
    compression: {platen_velocity_mm_s: 2000}
    consolidation: {ufr_target: 1.0e-2}
    servo: {max_velocity_mm_s: 2000}
    shear: {velocity_mm_s: 500}

validation:
  run:
    box: {width_mm: 300, height_mm: 180}
    compression: {platen_velocity_mm_s: 2000}
    consolidation: {ufr_target: 1.0e-2}
    servo: {max_velocity_mm_s: 2000}
    shear: {velocity_mm_s: 500}

# The children's growth at this velocity has no good value (docs/crushing_results.md,
# "Growth duration against shear rate", measured at 300 kPa, q0 = 5.5 MPa, first 1 mm):
# 10,000 steps (0.375 mm of shear, the paper profile's share) set off a cascade, 90 % of
# the originals crushed within 1 mm; 100,000 steps (the paper profile's 7.5 ms) leave ~5 %
# of the solid volume missing for 3.75 mm and tau/sigma collapses to 0.06. 30,000 steps
# (2.25 ms, 1.1 mm of shear) is the compromise: 17 % crushed by 1 mm, tau/sigma still
# rising. The crushed counts of this profile are set by the growth, not by the criterion:
# a pipeline preview, not a result.
crushing: {growth_steps: 30000}

threads: {prepare: 1, shear: 1, validation: 1}

rate: {groups: [unbreakable]}
scaling: {enabled: false}
seeds: {enabled: false}
vtk: {kinds: [main]}
