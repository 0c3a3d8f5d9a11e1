# Default profile: what `bash scripts/run.sh main` runs. Every figure and the claims, the
# full 6 x 4 matrix, in 1-1.5 hours on 2 free cores (measured from fresh clones,
# docs/workflow.md "Measured wall times"). To get there it departs from the paper profile
# in declared ways, each forced by a measurement (docs/crushing_results.md, "Cascades set
# the cost of a breakable run"; docs/workflow.md):
#   - a smaller box, 60 x 60 x 38 mm (1,139 spheres of 5 mm, the paper's 88:56 shape and
#     porosity), sheared 12 mm (20 % of its width; snapshots at 0, 10 and 20 %): at the
#     paper's 88 x 88 x 56 mm one breakable run at q0 = 3.0 MPa, 300 kPa had 31,766
#     particles by 2.6 mm and was on course for hours;
#   - only the original spheres crush (crushing.d_lim_mm 3.2 > the children's 3.15 mm):
#     with the paper's d_lim = 1 mm the children crush again and the particle count grows
#     ~8x per mm (19x the originals by 2.4 mm in this box); with 3.2 mm it stops at 4x
#     (measured: q0 = 3.0 MPa, 300 kPa, 99.4 % of the originals crushed by 3 mm, 4,535
#     particles, 8 min);
#   - shear velocity 250 mm/s instead of 12.5 (inertial number about 3e-3 instead of
#     <= 1.5e-4): NOT quasi-static; the captions and the index give each run's velocity and
#     inertial number; children grow over 40,000 steps (3 ms, 0.75 mm of shear);
#   - consolidation to an unbalanced-force ratio of 1e-2 instead of 1e-5 (the compaction is
#     the paper profile's: friction 0.25, 500 mm/s);
#   - a smaller validation box (300 x 300 x 180 mm instead of 500 x 500 x 300) at 500 mm/s;
#   - of the issue-6 studies only the rate series (unbreakable, 125/250/500 mm/s); the
#     inertial-mass-scaling pair and the seed scatter run in the paper profile.
#   snakemake --cores 2 --configfile config/profiles/default.yaml
profile: default
description: >-
  Default profile: the paper's matrix (6 groups x 4 axial stresses) on a 60 x 60 x 38 mm box
  (1,139 spheres of 5 mm; the paper's is 88 x 88 x 56 mm, 3,611 spheres) sheared 12 mm
  (20 % of the width) at 250 mm/s, 20x the paper profile's 12.5 mm/s (inertial number about
  3e-3; not quasi-static: the measured shear stress is rate dependent at this velocity, see
  docs/shear.md "Damping while shearing"), from specimens consolidated to UFR 1e-2 (paper:
  1e-5). Only the original spheres crush (d_lim 3.2 mm; paper: 1 mm, which lets the
  fragments crush again in a cascade too costly for this profile's budget). Validation box
  300 x 300 x 180 mm (paper: 500 x 500 x 300) at 500 mm/s. A pipeline preview, not a
  result: the paper profile is the reference.

main:
  run:
    box: {width_mm: 60, height_mm: 38}
    # The paper's 500 mm/s compaction and a servo cap of twice the shear velocity: with the
    # calibrated compaction friction (0.25) the packing of this box jams just above H, and at
    # 2000 mm/s (compaction and servo) the servo then chattered between 0 and 1.5 MPa without
    # converging (measured 2026-12-13).
    compression: {platen_velocity_mm_s: 500}
    consolidation: {ufr_target: 1.0e-2}
    servo: {max_velocity_mm_s: 500}
    # local damping 0.7 while shearing, as the paper profile
    shear: {velocity_mm_s: 250, displacement_mm: 12, local_damping: 0.7}
    output: {series_every_mm: 0.05, snapshots_mm: [0, 6, 12]}

validation:
  run:
    box: {width_mm: 300, height_mm: 180}
    # The paper profile's compaction (friction 0.25, 500 mm/s) and a servo cap of 500 mm/s:
    # frictionless at 2000 mm/s this box was graded (interior layers 0.44 to 0.35) at porosity
    # 0.42; friction at 2000 mm/s still left a weaker gradient (docs/shear_results.md,
    # "The validation specimen"). It costs about 10 min of CPU per preparation instead of 5.
    compression: {platen_velocity_mm_s: 500}
    consolidation: {ufr_target: 1.0e-2}
    servo: {max_velocity_mm_s: 500}
    shear: {velocity_mm_s: 500, local_damping: 0.7}

# Growth: 40,000 steps (3 ms) is 0.75 mm of shear at 250 mm/s. At 500 mm/s on the paper's
# box (docs/crushing_results.md, "Growth duration against shear rate") 10,000 steps set
# off a cascade and 100,000 left ~5 % of the solid volume missing for 3.75 mm; with only
# the originals crushing the cascade cannot happen, and 3 ms keeps the missing volume short.
crushing: {growth_steps: 40000, d_lim_mm: 3.2}

threads: {prepare: 1, shear: 1, validation: 1}

rate: {groups: [unbreakable]}
scaling: {enabled: false}
seeds: {enabled: false}
vtk: {kinds: [main]}
