# Default profile: what `bash scripts/run.sh main` runs. Every figure and the claims, the
# full 6 x 4 matrix at the paper's geometry (88 x 88 x 56 mm, 3,611 spheres of 5 mm,
# 17.6 mm of shear) on three specimens per stress (seeds 1-3), with the protocol of
# docs/protocol.md (issue 16). Each departure from the paper profile is declared there,
# section 5, with the ensemble test that bounds it:
#   - 200 mm/s at 250 kPa (12.5 in the paper), and the same inertial number at the other
#     stresses (155 / 179 / 219 mm/s at 150 / 200 / 300 kPa), after a 0.5 mm smooth start;
#   - contact stiffness x 0.1;
#   - no local damping in the bulk (0.7 in the paper), 0.7 on the growing children and their
#     listed neighbours (shear.crush_damping);
#   - children grow over 4.5 ms;
#   - only the original spheres crush (d_lim 3.2 mm; the paper's 1 mm lets fragments crush
#     again in a cascade this budget cannot pay for);
#   - q0 = 3.75, 4.5 and 5.0 MPa (the groups deciding fewest claims) shear on seeds 1-2
#     only, to fit the main job's budget;
#   - the validation box is the smaller preview of before (300 x 300 x 180 mm, 500 mm/s),
#     with the matrix's contact stiffness and local damping 0.3 (not measured at 0).
#   snakemake --cores 2 --configfile config/profiles/default.yaml
profile: default
description: >-
  Default profile: the paper's matrix (6 groups x 4 axial stresses, seeds 1-3; q0 = 3.75,
  4.5 and 5.0 MPa on seeds 1-2) at the paper's geometry (88 x 88 x 56 mm, 3,611 spheres of
  5 mm, 17.6 mm of shear, UFR 1e-5), at 200 mm/s at 250 kPa and the same inertial number (about 1.8e-3) at the other stresses,
  after a 0.5 mm smooth start, with contact stiffness x 0.1, no local damping in the bulk and
  0.7 on the growing children and their neighbours, children growing over 4.5 ms, and only the originals crushing (d_lim 3.2 mm; paper: 1 mm). The
  departures and the ensemble tests that bound them: docs/protocol.md, section 5.
  Validation box 300 x 300 x 180 mm (paper: 500 x 500 x 300) at 500 mm/s with the matrix's
  stiffness x 0.1 and local damping 0.3, a preview.

main:
  seeds: [1, 2, 3]
  seeds_by_group: {q3.75: [1, 2], q4.50: [1, 2], q5.00: [1, 2]}
  inertial_number_reference_kPa: 250
  run:
    contact: {stiffness_scale: 0.1}
    # dilation at 200 mm/s needs more than the default 100 mm/s cap (docs/shear.md, servo)
    servo: {max_velocity_mm_s: 200}
    shear: {velocity_mm_s: 200, ramp_mm: 0.5, local_damping: 0.0, crush_damping: 0.7}

validation:
  run:
    box: {width_mm: 300, height_mm: 180}
    # The paper profile's compaction (friction 0.25, 500 mm/s) and a servo cap of 500 mm/s:
    # a faster or frictionless compaction leaves this box graded in height (docs/shear_results.md,
    # "The validation specimen").
    compression: {platen_velocity_mm_s: 500}
    consolidation: {ufr_target: 1.0e-2}
    contact: {stiffness_scale: 0.1}
    servo: {max_velocity_mm_s: 500}
    shear: {velocity_mm_s: 500, local_damping: 0.3}

crushing: {growth_ms: 4.5, d_lim_mm: 3.2}

threads: {prepare: 1, shear: 1, validation: 1}

# No rate runs of its own: the protocol's rate test is study_scatter's (why and its cost:
# docs/protocol.md, section 5).
rate:
  enabled: false
  evidence: >-
    docs/protocol.md, section 5: study_scatter without bulk damping and the crushing zone at
    alpha 0.7, 250 kPa, five seeds a side, unbreakable and q0 = 5.5 MPa 200 against 100 mm/s,
    unbreakable 400 against 200 mm/s
scaling: {enabled: false}
seeds: {enabled: false}
vtk: {kinds: [main]}
