# Protocol study 4 (issue 16 step 3, docs/notebook/study_growth.md): the convergence of the
# children's growth duration at the protocol of study 1 (study_scatter: 250 kPa, 200 mm/s
# after the 0.5 mm ramp, stiffness x 0.1, d_lim 3.2 mm, UFR 1e-5), seeds 1-3, at q0 = 3.0
# and 5.5 MPa, sheared 8.8 mm. Growth 1.5 ms (study 1's) in the main matrix, 0.5, 4.5 and
# 13.5 ms in the variants: a factor 27.
#   snakemake --cores 2 --configfile config/profiles/study_growth.yaml -- protocol
profile: study_growth
description: >-
  Protocol study 4, growth convergence: study 1's protocol (stiffness x0.1, 200 mm/s, d_lim
  3.2 mm) at q0 3.0 and 5.5 MPa, 250 kPa, seeds 1-3, 8.8 mm, children growing over 0.5,
  1.5, 4.5 and 13.5 ms.

main:
  groups: [q3.00, q5.50]
  axial_stresses_kPa: [250]
  seeds: [1, 2, 3]
  run:
    contact: {stiffness_scale: 0.1}
    servo: {max_velocity_mm_s: 200}
    shear: {velocity_mm_s: 200, ramp_mm: 0.5, local_damping: 0.7, displacement_mm: 8.8}
    output: {snapshots_mm: [0, 2.0, 4.0, 8.8]}

crushing: {growth_ms: 1.5, d_lim_mm: 3.2}
threads: {prepare: 1, shear: 1, validation: 1}
validation: {enabled: false}
rate: {enabled: false}
scaling: {enabled: false}
seeds: {enabled: false}
vtk: {enabled: false}

variants:
  g05:
    crushing: {growth_ms: 0.5}
  g45:
    crushing: {growth_ms: 4.5}
  g135:
    crushing: {growth_ms: 13.5}
# A child advances its growth only while its mean stress is at most
# crushing.growth_pause_stress_ratio x the axial stress (default 5, docs/shear.md): the same
# durations with the limit at 2, so that a growing child cannot build the force that
# crushes its neighbours however short the ramp (docs/notebook/study_growth.md).
  p2g05:
    crushing: {growth_ms: 0.5, growth_pause_stress_ratio: 2}
  p2g15:
    crushing: {growth_ms: 1.5, growth_pause_stress_ratio: 2}
  p2g45:
    crushing: {growth_ms: 4.5, growth_pause_stress_ratio: 2}
# The convergence again with local damping 0.1 (docs/notebook/study_growth.md, "Growth at alpha = 0.1");
# and the literal d_lim = 1 mm cascade at each duration, seed 1's q0 = 3.0 MPa specimen to
# 4 mm (issue 16 step 3: the particle count against the displacement).
  a01g15:
    groups: [q5.50]
    shear: {local_damping: 0.1}
    crushing: {growth_ms: 1.5}
  a01g45:
    shear: {local_damping: 0.1}
    crushing: {growth_ms: 4.5}
  a01g135:
    shear: {local_damping: 0.1}
    crushing: {growth_ms: 13.5}
# alpha = 0.3 and 0.5 (why: docs/notebook/study_growth.md, "Growth at alpha = 0.1"); at 0.3, the default
# profile's damping, the growth convergence of both groups (docs/protocol.md, section 5).
  a03g45:
    shear: {local_damping: 0.3}
    crushing: {growth_ms: 4.5}
  a03g15:
    shear: {local_damping: 0.3}
    crushing: {growth_ms: 1.5}
  a03g135:
    shear: {local_damping: 0.3}
    crushing: {growth_ms: 13.5}
# q0 = 3.0 MPa at 40.5 ms, with contact dashpots instead of local damping, and in the layers
# damping frame (docs/notebook/study_growth.md and study_rate.md).
  a03g405:
    groups: [q3.00]
    shear: {local_damping: 0.3}
    crushing: {growth_ms: 40.5}
  cd02g45:
    groups: [q3.00]
    shear: {local_damping: 0.0, contact_damping_ratio: 0.2}
    crushing: {growth_ms: 4.5}
  a03g45lay:
    groups: [q3.00]
    shear: {local_damping: 0.3, damping_frame: layers}
    crushing: {growth_ms: 4.5}
  a05g45:
    groups: [q3.00]
    shear: {local_damping: 0.5}
    crushing: {growth_ms: 4.5}
  c15:
    groups: [q3.00]
    seeds: [1]
    shear: {local_damping: 0.1, displacement_mm: 4.0}
    crushing: {growth_ms: 1.5, d_lim_mm: 1.0}
    output: {snapshots_mm: [0, 2.0, 4.0]}
  c45:
    groups: [q3.00]
    seeds: [1]
    shear: {local_damping: 0.1, displacement_mm: 4.0}
    crushing: {growth_ms: 4.5, d_lim_mm: 1.0}
    output: {snapshots_mm: [0, 2.0, 4.0]}
  c135:
    groups: [q3.00]
    seeds: [1]
    shear: {local_damping: 0.1, displacement_mm: 4.0}
    crushing: {growth_ms: 13.5, d_lim_mm: 1.0}
    output: {snapshots_mm: [0, 2.0, 4.0]}
# Damping only where crushes release energy (docs/notebook/study_rate.md, "Damping where the
# crushes are"): no local damping in the bulk, alpha = 0.7 on the growing children and their
# listed neighbours (shear.crush_damping); its growth convergence.
  z07g45:
    shear: {local_damping: 0.0, crush_damping: 0.7}
    crushing: {growth_ms: 4.5}
  z07g135:
    shear: {local_damping: 0.0, crush_damping: 0.7}
    crushing: {growth_ms: 13.5}
# and the rate test under it: 100 against 200 mm/s; the same at alpha = 0.3
# everywhere (v100a03g45 against a03g45)
  v100z07g45:
    shear: {velocity_mm_s: 100, local_damping: 0.0, crush_damping: 0.7}
    crushing: {growth_ms: 4.5}
# and at 50 mm/s, the x 0.1 side of study_stiffness' rate series at x 1 (v50z07g450)
  v50z07g45:
    shear: {velocity_mm_s: 50, local_damping: 0.0, crush_damping: 0.7}
    crushing: {growth_ms: 4.5}
# the weak group's growth at the slower rates: does a longer growth still raise its
# strength where the shear is slower (rate x growth grid under the zone)?
  v100z07g135:
    groups: [q3.00]
    shear: {velocity_mm_s: 100, local_damping: 0.0, crush_damping: 0.7}
    crushing: {growth_ms: 13.5}
  v50z07g135:
    groups: [q3.00]
    shear: {velocity_mm_s: 50, local_damping: 0.0, crush_damping: 0.7}
    crushing: {growth_ms: 13.5}
# and the growth's stress cap halved (2.5 sigma), the x 0.1 side of study_stiffness' z07g450p25
  z07g45p25:
    groups: [q5.50]
    shear: {local_damping: 0.0, crush_damping: 0.7}
    crushing: {growth_ms: 4.5, growth_pause_stress_ratio: 2.5}
  v100a03g45:
    groups: [q3.00]
    shear: {velocity_mm_s: 100, local_damping: 0.3}
    crushing: {growth_ms: 4.5}
# a screen for the weak group: a little bulk damping (0.1) beside the zone's 0.7
  a01z07g45:
    shear: {local_damping: 0.1, crush_damping: 0.7}
    crushing: {growth_ms: 4.5}
  v100a01z07g45:
    groups: [q3.00]
    shear: {velocity_mm_s: 100, local_damping: 0.1, crush_damping: 0.7}
    crushing: {growth_ms: 4.5}
compare: [[ensemble, g05], [ensemble, g45], [ensemble, g135], [g45, g135], [p2g15, p2g05], [p2g15, p2g45],
          [ensemble, p2g15], [g45, p2g15], [a01g15, a01g45], [a01g45, a01g135], [a03g45, a03g15],
          [a03g45, a03g135], [a03g45, a03g45lay], [a03g135, a03g405], [a03g45, cd02g45],
          [z07g45, z07g135], [a03g45, z07g45], [v100z07g45, z07g45],
          [v100a03g45, a03g45], [v100a01z07g45, a01z07g45], [v50z07g45, v100z07g45],
          [z07g45, z07g45p25], [z07g45, a01z07g45],
          [v100z07g45, v100z07g135], [v50z07g45, v50z07g135], [z07g135, v100z07g135],
          [v100z07g135, v50z07g135]]
series:
  growth: {g05: growth 0.5 ms, ensemble: growth 1.5 ms, g45: growth 4.5 ms, g135: growth 13.5 ms}
  pause2: {p2g05: growth 0.5 ms pause 2, p2g15: growth 1.5 ms pause 2, p2g45: growth 4.5 ms pause 2}
  a01growth: {a01g15: growth 1.5 ms, a01g45: growth 4.5 ms, a01g135: growth 13.5 ms}
  cascade: {c15: growth 1.5 ms, c45: growth 4.5 ms, c135: growth 13.5 ms}
  a03growth: {a03g15: growth 1.5 ms, a03g45: growth 4.5 ms, a03g135: growth 13.5 ms}
  z07growth: {z07g45: growth 4.5 ms, z07g135: growth 13.5 ms}
  z07rate: {z07g45: 200 mm/s, v100z07g45: 100 mm/s, v50z07g45: 50 mm/s}
  z07g135rate: {z07g135: 200 mm/s, v100z07g135: 100 mm/s, v50z07g135: 50 mm/s}
