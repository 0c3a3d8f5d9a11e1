# Protocol study 3 (issue 16 step 4, docs/notebook/study_stiffness.md): study 1 (study_scatter)
# again at the paper's contact stiffness (kn = 5.5e8 N/m, stiffness_scale 1), seeds 1-3, to
# test whether stiffness x 0.1 changes any measure beyond the seed scatter. The children grow
# over 15 ms, ten times study 1's 1.5 ms, so that a growing child builds force on jammed
# neighbours at study 1's rate kn * dr/dt (docs/notebook/study_stiffness.md); every other key is
# study 1's. The test compares this ensemble with study 1's committed table.
#   snakemake --cores 2 --configfile config/profiles/study_stiffness.yaml -- protocol
profile: study_stiffness
description: >-
  Protocol study 3, contact stiffness: study 1 at the paper's kn (stiffness x1, growth 15 ms
  for study 1's growth force rate), seeds 1-3, against study 1 (stiffness x0.1, growth
  1.5 ms, seeds 1-5).

main:
  groups: [unbreakable, q5.50]
  axial_stresses_kPa: [250]
  seeds: [1, 2, 3]
  run:
    contact: {stiffness_scale: 1.0}
    servo: {max_velocity_mm_s: 200}
    shear: {velocity_mm_s: 200, ramp_mm: 0.5, local_damping: 0.7}

crushing: {growth_ms: 15, d_lim_mm: 3.2}
threads: {prepare: 1, shear: 1, validation: 1}
validation: {enabled: false}
rate: {enabled: false}
scaling: {enabled: false}
seeds: {enabled: false}
vtk: {enabled: false}
compare: [[study_scatter/ensemble, ensemble], [g15, g45], [g15, g135], [study_growth/g45, g450],
          [study_scatter/a01, a01], [study_scatter/a01b15, a01b], [study_scatter/a00, a00],
          [study_scatter/z07b, z07b], [study_growth/z07g45, z07g450], [v100z07g450, z07g450],
          [study_growth/z07g45, p1z07g45], [z07g450, p1z07g45], [study_scatter/a00, p1a00], [a00, p1a00],
          [v50z07g450, v100z07g450], [study_growth/v50z07g45, v50z07g450],
          [z07g450, z07g450p25], [study_growth/z07g45p25, z07g450p25],
          [z07g450, a01z07g450], [study_growth/a01z07g45, a01z07g450], [v100a00, a00],
          [study_scatter/v100a00, v100a00], [v50a00, v100a00], [v25a00, v50a00],
          [study_scatter/v100a00, v25a00], [study_scatter/v50a00, v25a00]]
series:
  z07g450rate: {z07g450: 200 mm/s, v100z07g450: 100 mm/s, v50z07g450: 50 mm/s}
# The rate series of both stiffnesses in the measures that decide the stiffness test
# (docs/notebook/study_stiffness.md), over the finished tables: `-- trends`
trends:
  unbreakablerate:
    x_label: shear velocity [mm/s]
    log_x: true
    measures: [weibull_crushed_q5.50, weibull_crushed_q3.00, coordination_mean, peak_ratio, final_height_change_mm]
    lines:
      x 1: {study_stiffness/a00: 200, study_stiffness/v100a00: 100, study_stiffness/v50a00: 50,
            study_stiffness/v25a00: 25}
      x 0.1: {study_scatter/v400a00: 400, study_scatter/a00: 200, study_scatter/v100a00: 100,
              study_scatter/v50a00: 50}
  breakablerate:
    x_label: shear velocity [mm/s]
    log_x: true
    measures: [crushed_fraction_by_8.8mm, peak_ratio, final_height_change_mm]
    lines:
      x 1, growth 45 ms: {study_stiffness/z07g450: 200, study_stiffness/v100z07g450: 100,
                          study_stiffness/v50z07g450: 50}
      x 0.1, growth 4.5 ms: {study_growth/z07g45: 200, study_growth/v100z07g45: 100, study_growth/v50z07g45: 50}

# Growth at the paper's stiffness (docs/notebook/study_stiffness.md; issue 16 step 3): the same
# specimens' first 4 mm with children growing over 1.5, 4.5 and 13.5 ms; and 8.8 mm with
# 45 ms, study_growth's 4.5 ms at x 0.1 in units of the growth's force rate kn * dr/dt.
variants:
  g15:
    groups: [q5.50]
    shear: {displacement_mm: 4.0}
    crushing: {growth_ms: 1.5}
    output: {snapshots_mm: [0, 2.0, 4.0]}
  g45:
    groups: [q5.50]
    shear: {displacement_mm: 4.0}
    crushing: {growth_ms: 4.5}
    output: {snapshots_mm: [0, 2.0, 4.0]}
  g135:
    groups: [q5.50]
    shear: {displacement_mm: 4.0}
    crushing: {growth_ms: 13.5}
    output: {snapshots_mm: [0, 2.0, 4.0]}
  g450:
    groups: [q5.50]
    shear: {displacement_mm: 8.8}
    crushing: {growth_ms: 45}
    output: {snapshots_mm: [0, 2.0, 4.0, 8.8]}

# The stiffness test of the unbreakable specimens again with local damping 0.1, the damping
# of study_scatter's variant a01 (why: docs/notebook/study_rate.md).
  a01:
    groups: [unbreakable]
    shear: {local_damping: 0.1}
# and the breakable specimens with local damping 0.1, the growth (15 ms, the main matrix's)
# matched in kn * dr/dt to study_scatter's a01b15 (x 0.1, 1.5 ms); seeds 2 and 3 (why two:
# docs/notebook/study_stiffness.md).
  a01b:
    groups: [q5.50]
    seeds: [2, 3]
    shear: {local_damping: 0.1}
# No local damping in the bulk (docs/notebook/study_rate.md, "Damping where the crushes are"):
# the unbreakable side of the stiffness test at alpha = 0.
  a00:
    groups: [unbreakable]
    shear: {local_damping: 0.0}
# and at half the rate: are the stiff specimen's stress histories (its originals' largest
# octahedral stresses, /stress_history) a dynamic effect that slowing the shear reduces?
  v100a00:
    groups: [unbreakable]
    shear: {velocity_mm_s: 100, local_damping: 0.0}
  v50a00:
    groups: [unbreakable]
    shear: {velocity_mm_s: 50, local_damping: 0.0}
  v25a00:
    groups: [unbreakable]
    shear: {velocity_mm_s: 25, local_damping: 0.0}
# and the breakable side: q0 = 5.5 MPa with the crushing zone at 0.7, growth 4.5 ms as the
# default profile's
  z07b:
    groups: [q5.50]
    shear: {local_damping: 0.0, crush_damping: 0.7}
    crushing: {growth_ms: 4.5}
# and with its growth matched in kn * dr/dt: 45 ms at x 1 against study_growth's z07g45
# (x 0.1, 4.5 ms, the default profile's), 8.8 mm, the g450 test under the crushing zone
  z07g450:
    groups: [q5.50]
    shear: {local_damping: 0.0, crush_damping: 0.7, displacement_mm: 8.8}
    crushing: {growth_ms: 45}
    output: {snapshots_mm: [0, 2.0, 4.0, 8.8]}
# and its rate test at the paper's kn: is the crushing x 1 adds at 200 mm/s dynamic?
  v100z07g450:
    groups: [q5.50]
    shear: {velocity_mm_s: 100, local_damping: 0.0, crush_damping: 0.7, displacement_mm: 8.8}
    crushing: {growth_ms: 45}
    output: {snapshots_mm: [0, 2.0, 4.0, 8.8]}
# and at 50 mm/s: does the paper's kn's crushing excess shrink toward x 0.1's as the rate falls?
  v50z07g450:
    groups: [q5.50]
    shear: {velocity_mm_s: 50, local_damping: 0.0, crush_damping: 0.7, displacement_mm: 8.8}
    crushing: {growth_ms: 45}
    output: {snapshots_mm: [0, 2.0, 4.0, 8.8]}
# Does the paper's kn act through the prepared specimen or during shear? The specimens
# prepared at x 1 sheared at x 0.1 (the engine keeps every spring's deformation: docs/shear.md,
# "Softening a prepared specimen"), against the same at x 0.1 throughout (study_growth/z07g45,
# study_scatter/a00) and at x 1 throughout (z07g450 with its growth matched, a00)
  p1z07g45:
    groups: [q5.50]
    contact: {stiffness_scale: 0.1}
    shear: {local_damping: 0.0, crush_damping: 0.7, displacement_mm: 8.8}
    crushing: {growth_ms: 4.5}
    output: {snapshots_mm: [0, 2.0, 4.0, 8.8]}
  p1a00:
    groups: [unbreakable]
    contact: {stiffness_scale: 0.1}
    shear: {local_damping: 0.0}
# Is the paper's kn's extra crushing the growing children's? Their growth pauses while their
# mean stress exceeds 5 sigma (crushing.growth_pause_stress_ratio); at half that cap, x 1
# against x 0.1 (study_growth's z07g45p25) and against the cap of 5 (z07g450)
  z07g450p25:
    groups: [q5.50]
    shear: {local_damping: 0.0, crush_damping: 0.7, displacement_mm: 8.8}
    crushing: {growth_ms: 45, growth_pause_stress_ratio: 2.5}
    output: {snapshots_mm: [0, 2.0, 4.0, 8.8]}
# Do the stiff contacts' faster vibrations make it (no bulk damping)? Bulk damping 0.1 beside
# the zone's 0.7, x 1 against x 0.1 (study_growth's a01z07g45) and against no bulk damping
  a01z07g450:
    groups: [q5.50]
    shear: {local_damping: 0.1, crush_damping: 0.7, displacement_mm: 8.8}
    crushing: {growth_ms: 45}
    output: {snapshots_mm: [0, 2.0, 4.0, 8.8]}
