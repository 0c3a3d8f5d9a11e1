# The paper profile (SPEC §1–2.4): the full test matrix at the paper's geometry, quasi-static.
# Snakemake loads this file first; a profile overlay given with --configfile (config/profiles/)
# is merged on top of it key by key (mappings merge, lists and values replace).
# Keys: workflow/schemas/config.schema.yaml; how to run: docs/workflow.md.
# Engine run keys under `run:` are docs/shear.md's; every key not given takes its default
# there ([paper]/[SPEC] values), and the result files echo them all.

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

main:                          # SPEC §1 test matrix: every group shears the same specimen per stress
  groups: [unbreakable, q3.00, q3.75, q4.50, q5.00, q5.50]
  axial_stresses_kPa: [150, 200, 250, 300]
  seeds: [1]                   # specimen seeds of the whole matrix (claims: ensembles, paired per seed)
  run:
    box: {width_mm: 88, height_mm: 56}
    specimen: {porosity: 0.455, diameter_mm: 5.0, density_kg_m3: 2650}
    consolidation: {ufr_target: 1.0e-5}
    # 12.5 mm/s at SPEC's local damping 0.7 (docs/shear.md, "Damping while shearing"): issue
    # 6's test (peak and residual tau/sigma within 2 % when the rate is halved) failed at 50
    # mm/s (residual +33 %) and at 25 mm/s (peak -4.1 %, residual -19 %; 150 kPa,
    # unbreakable, measured 2026-12-13 on the graded specimens of before c43afbc), so the
    # default is halved twice, as the issue prescribes. 12.5 against 6.25 mm/s is not
    # measured. A lower damping (0.1) removed the rate effect for unbreakable specimens but
    # cannot be used: breakable specimens then lose the axial stress when crushes release
    # energy (250 kPa, q0 5.5 MPa: the platen fell to 7-200 kPa within 0.15 mm).
    shear: {velocity_mm_s: 12.5, displacement_mm: 17.6, local_damping: 0.7}
    output: {series_every_mm: 0.05, snapshots_mm: [0, 8.8, 17.6]}

crushing:                      # breakable groups (docs/pipeline.md); q0_MPa comes from the group name
  weibull_modulus: 3.3
  d0_mm: 3.0
  d_lim_mm: 1.0
  deterministic: false
  # Children grow over 7.5 ms of simulated time (about 100,000 steps at dt 7.53e-8 s), i.e.
  # 0.094 mm of shear at 12.5 mm/s (docs/shear.md). A duration, not a step count: it keeps
  # its meaning when dt, the stiffness or the shear rate change. Profiles with a faster
  # shear shorten it (from 0.375 mm, its span at 50 mm/s) so that the growth spans a
  # comparable displacement.
  growth_ms: 7.5
  inertial_mass_scaling: true

validation:                    # SPEC §1 large direct shear test on granite (config/runs/validation_*.yaml)
  enabled: true
  axial_stresses_kPa: [100, 200, 300]
  run:
    box: {width_mm: 500, height_mm: 300}
    specimen:
      porosity: 0.46
      density_kg_m3: 2680      # granite, relative density 2.68 [paper]
      gradation:               # [decided] SPEC §1 sieve table, % passing by mass
        - {size_mm: 45,   percent_passing: 100}
        - {size_mm: 40,   percent_passing: 90}
        - {size_mm: 31.5, percent_passing: 70}
        - {size_mm: 25,   percent_passing: 52}
        - {size_mm: 20,   percent_passing: 38}
        - {size_mm: 16,   percent_passing: 25}
        - {size_mm: 12.5, percent_passing: 12}
        - {size_mm: 10,   percent_passing: 0}
    # Compaction with the engine's friction 0.25, as the main runs. Porosity 0.46 is looser
    # than this gradation can stand: at any compaction friction (0.25, 0.5, 1.0) it reaches H
    # unjammed and settles under the servo to 0.43-0.44. Frictionless compaction (until
    # 2026-12-13) left it graded (interior layers 0.44 at the bottom to 0.35 above mid-height)
    # at 0.42 and coordination 1.7 (docs/shear_results.md, "The validation specimen").
    shear: {velocity_mm_s: 12.5, displacement_mm: 50, local_damping: 0.7}  # as main (unmeasured for this box)
    output: {series_every_mm: 0.25, snapshots_mm: [0, 25, 50]}

rate:                          # issue 6: rate independence, default velocity x factors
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
