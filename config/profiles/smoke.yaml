# Smoke profile (CI): every rule and every figure of the paper profile on tiny specimens.
#   snakemake --cores 2 --configfile config/profiles/smoke.yaml
# Merged on top of config/config.yaml (mappings merge key by key, lists replace).
# Only sizes, tolerances and rates differ from the paper; every physical parameter stays.
# The numbers mean nothing physically: this checks that the pipeline runs end to end.
profile: smoke
description: >-
  Smoke profile: 36 x 36 x 24 mm box (about 260 spheres of 5 mm), UFR 1e-4, 2 mm of shear at
  1000 mm/s (inertial number about 1e-2, 20x the paper's rate); validation box 100 x 100 x 80 mm with the 10-20 mm part of the sieve table.
  Checks the pipeline, not the physics.

main:
  # One seed (why: docs/claims.md, "Ensembles in CI"); the ensemble verdicts are tested on
  # synthetic worlds.
  seeds: [1]
  run:
    box: {width_mm: 36, height_mm: 24}
    # 2000 mm/s blows up this small box. Frictionless compaction: with the calibrated 0.25 the
    # packing of this 7-diameter box jams at 29 mm, far above its 24 mm (porosity 0.52).
    compression: {platen_velocity_mm_s: 1000, friction: 0.0}
    consolidation: {ufr_target: 1.0e-4}
    servo: {max_velocity_mm_s: 2000}
    shear: {velocity_mm_s: 1000, displacement_mm: 2.0, local_damping: 0.7}   # measured settings
    output: {series_every_mm: 0.02, snapshots_mm: [0, 1.0, 2.0]}
    run: {rebuild_every_steps: 2000}

validation:
  run:
    # The sieve table (docs/spec.md §1) needs a box of at least 4 x 45 mm; the smoke box takes its 10-20 mm part
    # (about 160 particles) so that Figs. 4-5 have something to draw in seconds.
    box: {width_mm: 100, height_mm: 80}
    specimen:
      gradation:
        - {size_mm: 20,   percent_passing: 100}
        - {size_mm: 16,   percent_passing: 60}
        - {size_mm: 12.5, percent_passing: 30}
        - {size_mm: 10,   percent_passing: 0}
    compression: {platen_velocity_mm_s: 1000, friction: 0.0}  # a pipeline check, as main
    consolidation: {ufr_target: 1.0e-3}
    servo: {max_velocity_mm_s: 5000}
    shear: {velocity_mm_s: 2500, displacement_mm: 5.0, local_damping: 0.7}
    output: {series_every_mm: 0.05, snapshots_mm: [0, 2.5, 5.0]}
    run: {rebuild_every_steps: 2000}

# The children grow for 0.375 ms: 0.375 mm of shear at this velocity (1000 mm/s), about
# 5,000 steps at this specimen's dt of 7.53e-8 s. The paper profile's 7.5 ms would span
# 7.5 mm here, longer than the 2 mm test, and the breakable specimens would shear with most
# of their children's volume missing.
crushing: {growth_ms: 0.375}

threads: {prepare: 1, shear: 1, validation: 1}

seeds: {seeds: [1, 2], axial_stresses_kPa: [150]}
vtk: {runs: [q3.00_s300, validation_s100]}
