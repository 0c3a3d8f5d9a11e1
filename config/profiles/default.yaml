# Default profile: what `bash scripts/run.sh main` runs. Every figure and the claims, the
# full 6 x 4 matrix at the paper's geometry (88 x 88 x 56 mm, 3,611 spheres of 5 mm,
# 17.6 mm of shear), in under 2 hours on 2 free cores (docs/workflow.md, "Measured wall
# times"). To get there it departs from the paper profile in declared ways, each forced by
# a measurement (docs/workflow.md, "The default profile's departures, measured"):
#   - shear velocity 1000 mm/s instead of 12.5 (inertial number about 1e-2 instead of
#     <= 1.5e-4): NOT quasi-static; the captions and the index give each run's velocity and
#     inertial number;
#   - only the original spheres crush (crushing.d_lim_mm 3.2 > the children's 3.15 mm): with
#     the paper's 1 mm the fragments crush again in a cascade this budget cannot pay for;
#   - children grow for 3 ms (3 mm of shear at this velocity);
#   - consolidation to an unbalanced-force ratio of 1e-2 instead of 1e-5 (the compaction is
#     the paper profile's: friction 0.25, 500 mm/s);
#   - a smaller validation box (300 x 300 x 180 mm instead of 500 x 500 x 300) at 500 mm/s;
#   - of the issue-6 studies only the rate series (unbreakable, 500 and 1000 mm/s); the
#     inertial-mass-scaling pair and the seed scatter run in the paper profile.
#   snakemake --cores 2 --configfile config/profiles/default.yaml
profile: default
description: >-
  Default profile: the paper's matrix (6 groups x 4 axial stresses) at the paper's geometry
  (88 x 88 x 56 mm, 3,611 spheres of 5 mm, 17.6 mm of shear) at 1000 mm/s, 80x the paper
  profile's 12.5 mm/s (inertial number about 1e-2; not quasi-static: the measured shear
  stress is rate dependent at this velocity, see the rate figure and docs/shear.md "Damping
  while shearing"), from specimens consolidated to UFR 1e-2 (paper: 1e-5). Only the
  original spheres crush (d_lim 3.2 mm; paper: 1 mm, which lets the fragments crush again
  in a cascade too costly for this profile's budget). Validation box 300 x 300 x 180 mm
  (paper: 500 x 500 x 300) at 500 mm/s. A pipeline preview, not a result: the paper
  profile is the reference.

main:
  # Seeds of the main matrix: the claims' verdicts need >= 2 (one seed is inconclusive);
  # each extra seed adds a full 6 x 4 matrix to the run time.
  seeds: [1]
  run:
    # The paper's 88 x 88 x 56 mm box (config/config.yaml), compacted as in the paper
    # profile (friction 0.25 at 500 mm/s), to UFR 1e-2, with a servo cap of 500 mm/s so that
    # the platen can follow the dilation at 1000 mm/s of shear (the paper profile's 100 mm/s
    # cannot: docs/workflow.md, "The default profile's departures, measured").
    compression: {platen_velocity_mm_s: 500}
    consolidation: {ufr_target: 1.0e-2}
    servo: {max_velocity_mm_s: 500}
    # 17.6 mm (20 % of the width) at 1000 mm/s, local damping 0.7 as the paper profile
    shear: {velocity_mm_s: 1000, local_damping: 0.7}

validation:
  run:
    box: {width_mm: 300, height_mm: 180}
    # The paper profile's compaction (friction 0.25, 500 mm/s) and a servo cap of 500 mm/s:
    # a faster or frictionless compaction leaves this box graded in height (docs/shear_results.md,
    # "The validation specimen").
    compression: {platen_velocity_mm_s: 500}
    consolidation: {ufr_target: 1.0e-2}
    servo: {max_velocity_mm_s: 500}
    shear: {velocity_mm_s: 500, local_damping: 0.7}

# Growth: 3 ms (about 40,000 steps at dt 7.53e-8 s, 3 mm of shear at 1000 mm/s), with the
# children's volume partly missing meanwhile; no growth duration has been shown converged at
# this rate (docs/workflow.md, "The default profile's departures, measured").
crushing: {growth_ms: 3.0, d_lim_mm: 3.2}

threads: {prepare: 1, shear: 1, validation: 1}

rate: {groups: [unbreakable], factors: [0.5, 1.0]}
scaling: {enabled: false}
seeds: {enabled: false}
vtk: {kinds: [main]}
