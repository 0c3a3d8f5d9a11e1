# The paper profile (docs/spec.md §1–2.4): the full test matrix at the paper's geometry, quasi-static.
# Snakemake loads this file first; a profile overlay given with --configfile (config/profiles/)
# is merged on top of it key by key (mappings merge, lists and values replace).
# Keys: workflow/schemas/config.schema.yaml; how to run: docs/workflow.md.
# Engine run keys under `run:` are docs/shear.md's; every key not given takes its default
# there (the paper's values and those decided in docs/spec.md), and the result files echo them all.

profile: paper                 # outputs under results/<profile>/
description: >-
  Paper profile: 6 groups x 4 axial stresses at 88 x 88 x 56 mm, 3,611 spheres, UFR 1e-5,
  17.6 mm of shear at 12.5 mm/s (I <= 1.5e-4), validation box 500 x 500 x 300 mm.
build_dir: build               # the engine is <build_dir>/engine/crushbox (built if missing)
seed: 1                        # specimen seed of every run but the seed-scatter ones

threads:                       # engine threads per job (crushbox --threads), Snakemake's `threads`
  prepare: 1
  shear: 1
  validation: 2

main:                          # docs/spec.md §1 test matrix: every group shears the same specimen per stress
  groups: [unbreakable, q3.00, q3.75, q4.50, q5.00, q5.50]
  axial_stresses_kPa: [150, 200, 250, 300]
  seeds: [1]                   # specimen seeds of the whole matrix (claims: ensembles, paired per seed)
  run:
    box: {width_mm: 88, height_mm: 56}
    specimen: {porosity: 0.455, diameter_mm: 5.0, density_kg_m3: 2650}
    consolidation: {ufr_target: 1.0e-5}
    # 12.5 mm/s at local damping 0.7 (docs/spec.md §2.1): a quarter of the engine's default,
    # because halving 50 and then 25 mm/s still moved τ/σ. The measurements, and why a lower
    # damping cannot stand in for a lower velocity (breakable specimens lose the axial
    # stress), are in docs/shear.md, "Damping while shearing"; whether 12.5 mm/s is slow
    # enough is the rate study's question (the `rate` block below, docs/spec.md §2.4).
    shear: {velocity_mm_s: 12.5, displacement_mm: 17.6, local_damping: 0.7}
    output: {series_every_mm: 0.05, snapshots_mm: [0, 8.8, 17.6]}

crushing:                      # breakable groups (docs/pipeline.md); q0_MPa comes from the group name
  weibull_modulus: 3.3
  d0_mm: 3.0
  d_lim_mm: 1.0
  deterministic: false
  # Children grow over 7.5 ms of simulated time (docs/spec.md §2.3; about 100,000 steps at
  # dt 7.53e-8 s, 0.094 mm of shear at 12.5 mm/s). A duration, not a step count, so that it
  # keeps its meaning when dt, the stiffness or the shear rate change; profiles with a faster
  # shear shorten it so that the growth spans a comparable displacement (docs/crushing_results.md,
  # "Growth duration against shear rate").
  growth_ms: 7.5
  inertial_mass_scaling: true

validation:                    # docs/spec.md §1 large direct shear test on granite (config/runs/validation_*.yaml)
  enabled: true
  axial_stresses_kPa: [100, 200, 300]
  run:
    box: {width_mm: 500, height_mm: 300}
    specimen:
      porosity: 0.46
      density_kg_m3: 2680      # granite, relative density 2.68 [paper]
      gradation:               # [decided] docs/spec.md §1 sieve table, % passing by mass
        - {size_mm: 45,   percent_passing: 100}
        - {size_mm: 40,   percent_passing: 90}
        - {size_mm: 31.5, percent_passing: 70}
        - {size_mm: 25,   percent_passing: 52}
        - {size_mm: 20,   percent_passing: 38}
        - {size_mm: 16,   percent_passing: 25}
        - {size_mm: 12.5, percent_passing: 12}
        - {size_mm: 10,   percent_passing: 0}
    # Compacted with the engine's friction 0.25, as the main runs: frictionless compaction
    # leaves this gradation graded in height. Porosity 0.46 is looser than the gradation can
    # stand, so the servo settles it to about 0.44; the measurements are in
    # docs/shear_results.md, "The validation specimen".
    shear: {velocity_mm_s: 12.5, displacement_mm: 50, local_damping: 0.7}  # as main; its rate effect is not measured
    output: {series_every_mm: 0.25, snapshots_mm: [0, 25, 50]}

rate:                          # rate independence (docs/spec.md §2.4): default velocity x factors
  enabled: true
  groups: [q3.00, unbreakable]
  axial_stress_kPa: 150
  factors: [0.5, 1.0, 2.0]

scaling:                       # issue 6: inertial-mass scaling of fragments on/off
  enabled: true
  group: q3.00
  axial_stress_kPa: 150

seeds:                         # issue 6: seed scatter (the main seed is the main run)
  enabled: true
  seeds: [1, 2, 3]
  groups: [unbreakable, q3.00]
  axial_stresses_kPa: [150, 300]

vtk:                           # ParaView export (analysis.vtk) of these kinds of runs
  enabled: true
  kinds: [main]

fragments:                     # Fig. 6: the engine's own fragment pattern
  diameter_mm: 5.0
  seed: 1
  parent_id: 0

figures: [fig04_psd, fig05_validation, fig06_fragments, fig07_crushed_3d, fig08_crushed_section,
          fig09_size_classes, fig10_shear_stress, fig11_envelopes, fig12_height_change,
          fig13_rose_vertical, fig14_rose_horizontal,
          rate_independence, scaling_effect]   # issue 6 (a profile without those runs gets a "not run" figure)
