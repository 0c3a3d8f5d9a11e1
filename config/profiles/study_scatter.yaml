# Protocol study 1 (issue 16, docs/notebook/study_scatter.md): the yardstick. Five
# independent specimens of the paper's specimen (88 x 88 x 56 mm, 3,611 spheres of 5 mm,
# porosity 0.455) at 250 kPa, sheared unbreakable and at q0 = 5.5 MPa to 17.6 mm, with the
# smooth start. Departures from the paper profile, all declared and each the subject of a
# later study (docs/notebook/): 200 mm/s (I ~ 2e-3), contact stiffness x 0.1, children
# grow over 1.5 ms (0.3 mm of shear), only the originals crush (d_lim 3.2 mm). Consolidation
# is the paper's (UFR 1e-5; its cost: docs/notebook/studies_setup.md, "Budget").
#   snakemake --cores 2 --configfile config/profiles/study_scatter.yaml -- protocol
profile: study_scatter
description: >-
  Protocol study 1, seed scatter: paper specimen at 250 kPa, unbreakable and q0 5.5 MPa,
  5 seeds, 200 mm/s after a 0.5 mm smooth start, stiffness x0.1, growth 1.5 ms, d_lim 3.2 mm,
  UFR 1e-5.

main:
  groups: [unbreakable, q5.50]
  axial_stresses_kPa: [250]
  seeds: [1, 2, 3, 4, 5]
  run:
    contact: {stiffness_scale: 0.1}
    # dilation at 200 mm/s needs more than the default 100 mm/s cap (docs/shear.md, servo)
    servo: {max_velocity_mm_s: 200}
    shear: {velocity_mm_s: 200, ramp_mm: 0.5, local_damping: 0.7}

crushing: {growth_ms: 1.5, d_lim_mm: 3.2}
threads: {prepare: 1, shear: 1, validation: 1}
validation: {enabled: false}
rate: {enabled: false}
scaling: {enabled: false}
seeds: {enabled: false}
vtk: {enabled: false}

# The start of shear at this rate (docs/notebook/study_start.md): the first 1 mm of
# every seed's q0 5.5 and unbreakable specimens again, without and with the 0.5 mm ramp,
# rows every 0.005 mm.
variants:
  start0:
    shear: {ramp_mm: 0, displacement_mm: 1.0}
    output: {series_every_mm: 0.005, snapshots_mm: [0, 0.5, 1.0]}
  start05:
    shear: {ramp_mm: 0.5, displacement_mm: 1.0}
    output: {series_every_mm: 0.005, snapshots_mm: [0, 0.5, 1.0]}

# The rate (docs/notebook/study_rate.md): the same specimens sheared to 17.6 mm at twice the
# velocity; growth stays 1.5 ms (a physical time) and the ramp 0.5 mm.
  v400:
    shear: {velocity_mm_s: 400}
# The candidate protocol of docs/notebook/study_growth.md (children growing over 4.5 ms) to
# 17.6 mm, and the rate test on it: 100 mm/s against 200 mm/s. The unbreakable runs of g45
# are the main ensemble's (crushing keys do not apply to them).
  g45:
    crushing: {growth_ms: 4.5}
  v100:
    shear: {velocity_mm_s: 100}
    crushing: {growth_ms: 4.5}

# The rate effect's suspect, local damping (docs/notebook/study_rate.md): the unbreakable runs at
# 200 and 400 mm/s with alpha = 0.1 instead of 0.7 (a01, v400a01), and the breakable ones with
# the candidate growth of 4.5 ms (a01b, v400a01b).
  a01:
    groups: [unbreakable]
    shear: {local_damping: 0.1}
  v400a01:
    groups: [unbreakable]
    shear: {velocity_mm_s: 400, local_damping: 0.1}
  a01b:
    groups: [q5.50]
    shear: {local_damping: 0.1}
    crushing: {growth_ms: 4.5}
  v400a01b:
    groups: [q5.50]
    shear: {velocity_mm_s: 400, local_damping: 0.1}
    crushing: {growth_ms: 4.5}
# The rate test one halving further for the breakable group (why: docs/notebook/study_rate.md):
# 100 mm/s against 200 with alpha = 0.1.
  v100a01b:
    groups: [q5.50]
    shear: {velocity_mm_s: 100, local_damping: 0.1}
    crushing: {growth_ms: 4.5}
# alpha = 0.3 (why: docs/notebook/study_growth.md, "Growth at alpha = 0.1"): the unbreakable specimen and
# q0 = 5.5 MPa against alpha = 0.1.
  a03:
    groups: [unbreakable]
    shear: {local_damping: 0.3}
  a03b:
    groups: [q5.50]
    shear: {local_damping: 0.3}
    crushing: {growth_ms: 4.5}
# and the rate test at alpha = 0.3: 400 against 200 mm/s unbreakable, 200 against 100 breakable
  v400a03:
    groups: [unbreakable]
    shear: {velocity_mm_s: 400, local_damping: 0.3}
  v100a03b:
    groups: [q5.50]
    shear: {velocity_mm_s: 100, local_damping: 0.3}
    crushing: {growth_ms: 4.5}
# The breakable side of the stiffness test at alpha = 0.1 (docs/notebook/study_stiffness.md):
# growth 1.5 ms, whose force rate kn * dr/dt study_stiffness's a01b matches at x 1 with 15 ms.
  a01b15:
    groups: [q5.50]
    shear: {local_damping: 0.1}
# Local damping in the layers frame (docs/notebook/study_rate.md, "The damping frame is not the cause"): the
# rate tests of a03 / v400a03 and a03b / v100a03b again, damped about each layer's mean flow.
  a03lay:
    groups: [unbreakable]
    shear: {local_damping: 0.3, damping_frame: layers}
  v400a03lay:
    groups: [unbreakable]
    shear: {velocity_mm_s: 400, local_damping: 0.3, damping_frame: layers}
  a03blay:
    groups: [q5.50]
    shear: {local_damping: 0.3, damping_frame: layers}
    crushing: {growth_ms: 4.5}
  v100a03blay:
    groups: [q5.50]
    shear: {velocity_mm_s: 100, local_damping: 0.3, damping_frame: layers}
    crushing: {growth_ms: 4.5}
# The breakable and the unbreakable rate tests at alpha = 0.3 completed to three rates
# (100, 200, 400 mm/s) (docs/notebook/study_rate.md, "What the height change's rate
# effect is").
  v100a03:
    groups: [unbreakable]
    shear: {velocity_mm_s: 100, local_damping: 0.3}
  v400a03b:
    groups: [q5.50]
    shear: {velocity_mm_s: 400, local_damping: 0.3}
    crushing: {growth_ms: 4.5}
  v50a03:
    groups: [unbreakable]
    shear: {velocity_mm_s: 50, local_damping: 0.3}
# Contact dashpots instead of local damping, a screen (docs/notebook/study_rate.md, "Contact
# dashpots instead of local damping, a screen"): the unbreakable rate test at 0.2 of critical damping and alpha = 0.
  cd02:
    groups: [unbreakable]
    shear: {local_damping: 0.0, contact_damping_ratio: 0.2}
  v400cd02:
    groups: [unbreakable]
    shear: {velocity_mm_s: 400, local_damping: 0.0, contact_damping_ratio: 0.2}
# Damping only where crushes release energy (docs/notebook/study_rate.md, "Damping where the
# crushes are"): no local damping in the bulk; the growing children and their listed
# neighbours at alpha = 0.7 (shear.crush_damping). The rate tests of both groups.
  a00:
    groups: [unbreakable]
    shear: {local_damping: 0.0}
  v100a00:
    groups: [unbreakable]
    shear: {velocity_mm_s: 100, local_damping: 0.0}
  v400a00:
    groups: [unbreakable]
    shear: {velocity_mm_s: 400, local_damping: 0.0}
# and at 50 mm/s, the level study_stiffness's x 1 series (v100a00, v50a00, v25a00) is held
# against; three seeds, as that series has
  v50a00:
    groups: [unbreakable]
    seeds: [1, 2, 3]
    shear: {velocity_mm_s: 50, local_damping: 0.0}
  z07b:
    groups: [q5.50]
    shear: {local_damping: 0.0, crush_damping: 0.7}
    crushing: {growth_ms: 4.5}
  v100z07b:
    groups: [q5.50]
    shear: {velocity_mm_s: 100, local_damping: 0.0, crush_damping: 0.7}
    crushing: {growth_ms: 4.5}
compare: [[start0, start05], [ensemble, v400], [ensemble, g45], [g45, v100], [g45, a01], [a01, v400a01],
          [a01b, v400a01b], [a01b15, a01b], [v100a01b, a01b], [a01, a03], [a01b, a03b], [a03, v400a03], [v100a03b, a03b],
          [a03, a03lay], [a01, a03lay], [a03lay, v400a03lay], [a03b, a03blay], [a01b, a03blay], [v100a03blay, a03blay],
          [v100a03, a03], [a03b, v400a03b], [v50a03, v100a03], [cd02, v400cd02],
          [v100a00, a00], [a00, v400a00], [a03, a00], [v100z07b, z07b], [a03b, z07b],
          [v50a00, v100a00]]
