# Thresholds of the claims checker (analysis/claims/; definitions in docs/claims.md), loaded
# by analysis/config.py. Chosen from the paper's words (docs/spec.md §4, paper §3) and from the
# statistics of the ensemble, not tuned to results: a failing claim is a finding. The
# workflow copies this file into the manifest's "claims" dict; the checker falls back to this
# file when it is absent. Units are in the key names.

# Parameters of the metrics themselves (analysis/summarise.py uses them too, so that the
# summaries and the verdicts measure the same thing).
analysis:
  # Running-mean window for the peak and for curve separation: 0.5 mm = 10 output rows
  # (series_every_mm = 0.05), a tenth of a particle diameter; long enough to average out
  # single-row stick-slip drops, short against the 17.6 mm of shear.
  smooth_mm: 0.5
  # Residual stress = mean over the last 10 % of the displacement (15.8–17.6 mm): the paper
  # gives no definition; the last tenth is the part of Fig. 10 it calls residual.
  residual_fraction: 0.1
  # "particles started to crush" = the collective onset (analysis/metrics.py
  # collective_onset): the displacement at which this fraction of the originals has crushed,
  # the crushes at the first step of shear left out. Why 1 %: under Weibull survival
  # exp(-(d/d0)^3 (q/q0)^m), m = 3.3, d = 5 mm, d0 = 3 mm, the weakest fraction f of the
  # originals is weaker than q0 * 0.628 * (-ln(1-f))^(1/m): the weakest one of 3,611
  # (f = 1/3611) at 0.053 q0, the weakest 1 % (36 originals) at 0.156 q0, 5 % at 0.256 q0.
  # The strength of the k-th weakest scatters between specimens by about psi1(k)^(1/2)/m
  # (the log of a Gamma(k) order statistic over m): 39 % for k = 1, 5 % for k = 36. So the
  # first event is one particle in the weak tail whose strength is barely determined, while
  # 1 % is decided by the specimen's stress (to 5 % in strength) and is still the start of
  # crushing (Fig. 10's separation needs crushing to move tau; 36 of 3,611 is the least the
  # paper's Fig. 7 would show as a visible cluster). The first event is kept as context.
  onset_fraction: 0.01
  # Reference strengths q0 [MPa] at which the summaries evaluate the Weibull expectation of
  # the crushed fraction on a run's stress histories (docs/shear.md, "Stress histories"):
  # the paper's weakest and strongest groups.
  stress_history_q0_MPa: [3.0, 5.5]
  # A crush event is "along" a line if the line passes through the crushed particle: its
  # centre within one original particle radius (2.5 mm) of the box diagonal / shear plane.
  diagonal_band_mm: 2.5
  shear_band_mm: 2.5
  # The start of shear (summaries' "start", issue 16): crushes whose centre lies within one
  # particle diameter (5 mm) of the upper box's trailing wall, in the upper half, count as
  # "at the trailing wall" (where an impulsive start crushes: docs/workflow.md, "The impulsive start").
  trailing_wall_band_mm: 5.0
  # Porosity profile of the consolidated specimen (summaries' "specimen"): horizontal layers
  # 1.4 largest-particle diameters thick (7 mm in the paper's box: 8 layers over 56 mm, thick
  # enough to average out the layering of spheres), in the interior 2 diameters from the side
  # walls, where the walls' own ordering has faded. Reported, not a verdict.
  porosity_layer_diameters: 1.4
  porosity_margin_diameters: 2.0

ensemble:
  # How a comparison becomes a verdict (analysis/claims/verdict.py, docs/claims.md "Ensemble
  # verdicts"). Each comparison is a signed statistic per seed (a paired difference within
  # one seed's specimens, or a value minus a threshold) whose claimed direction is positive,
  # tested on its own seeds: Student's t with its own scatter and n - 1 degrees of freedom;
  # the sign test where a seed's value is censored; exact where every seed gives the same
  # value by design. A comparison passes at one-sided `alpha` (a claim passes only if all of
  # its statements do: intersection-union, false-pass rate <= alpha); failures are Holm's
  # step-down over every comparison of the claim (family-wise false-fail rate <= alpha).
  # No scatter is pooled between comparisons: with 2-3 seeds a cell no test can show two
  # cells' variances equal, and a wide cell pooled with narrow ones passes falsely too often
  # (docs/claims.md, "No pooling").
  alpha: 0.025
  # Scatter to use when a comparison has a single seed, per statistic (same keys as the
  # comparisons' `quantity`, units of the statistic). Left empty on purpose: a guessed
  # scatter would turn single realizations back into verdicts. A single seed is inconclusive.
  fallback_sd: {}
  # The most seeds a profile could shear for one cell (the main job's cost per seed:
  # docs/claims.md, "How a claim is decided"): an inconclusive part that would need more,
  # at its observed effect and scatter, is reported as not affordable.
  affordable_seeds: 10

tolerances:
  # Resolution margins added to the scatter margin (measurement resolution, not scatter):
  # displacements (onsets, separations) are read off output rows 0.05 mm apart, so two rows.
  displacement_abs_mm: 0.1
  # "close to" a displacement = within 10 % of the total shear displacement (1.76 mm of
  # 17.6 mm, a third of a particle diameter).
  close_fraction_of_displacement: 0.1
  # "about X" = within ±50 % of X (so "about 20 %" = 10–30 %).
  about_rel: 0.5
  # Anisotropy a: 0.02, the statistical resolution of a second-order fit to a few thousand
  # contacts (≈ sqrt(2/C) for C ≈ 5000): a margin of every anisotropy comparison, and roses
  # whose a(0 %) is below it are near-isotropic and skipped (no direction to lose).
  anisotropy_abs: 0.02

run_checks:
  # A comparison that uses a run failing one of these checks is "not evaluable: run checks"
  # (with the reason), whatever its numbers say; claims.md still shows what it would be.
  # The servo must hold the axial stress: mean |sigma - sigma_target| / sigma_target at most
  # 5 %, five times the servo's aim of 1 % (docs/shear.md).
  servo_mean_abs_deviation_max: 0.05
  # Quasi-static: median inertial number over the shear at most the largest at which the
  # ensemble rate test has passed for both groups, rounded up to two digits (the evidence and
  # why the rounding is harmless: docs/claims.md, "Run gating").
  inertial_number_max: 1.9e-3
  # Local damping's share of the walls' work (analysis/metrics.py damping_work_fraction) in an
  # unbreakable run, where it is a drag on the shearing, per local damping alpha of the shear:
  # at most the share at the fastest rate that passed the ensemble rate test at that alpha plus
  # two of that ensemble's standard deviations, so that a run within its scatter passes. The
  # share that is harmless depends on alpha, so an unbreakable run at an alpha not listed is
  # gated. Breakable runs are not gated on it: there damping also takes the energy the crushes
  # and the growth release, and the breakable group's own rate test stands in (the numbers:
  # docs/claims.md, "Run gating").
  unbreakable_damping_work_fraction_max_by_local_damping: {0.0: 0.0, 0.1: 0.07, 0.3: 0.12}
  # Originals crushed at the first step of shear (already above their strength before
  # shearing) at most the onset fraction: more, and the collective onset is decided by the
  # consolidation, not by the shear. It gates only the comparisons that read the onset: the
  # crushes themselves belong to the paper's protocol (one consolidated specimen per stress,
  # crushing from the start of shear) and count in every crushed fraction.
  first_step_crushed_fraction_max: 0.01
  # Records a summary must carry for the checks above to be made; a run lacking one is gated
  # ("missing record").
  required_records: [servo, inertial_number, engine_balances, curves]

C1:
  # "increased with the increase of the shear displacement" is said of the whole test, so the
  # count must still rise in its second half, not stop after an early burst (any count that is
  # not flat has more at the end than at half). The crush events of the second half of the
  # displacement must exceed this fraction of the run's final count: a tenth over half the
  # axis is a fifth of the mean slope, the least a count-against-displacement curve shows as
  # still rising; a count growing steadily from its onset adds half or more.
  second_half_min: 0.1
  # "... and axial pressure": the order over the axial stresses along the shear, not only at
  # its end (Fig. 9's count): per group, events per original rise with the stress at these
  # fractions of the shear displacement. A group with no crush yet at a fraction is not compared.
  displacement_fractions: [0.25, 0.5, 0.75, 1.0]
C3:
  # "q0 larger than 4.5 MPa": the groups above 4.5 MPa.
  groups: [q5.00, q5.50]
  # "more than 90 % of the particles were uncrushed": the paper's number.
  uncrushed_min: 0.90
C4:
  group: q3.00
  sigma_kPa: 250
  sigma_more_kPa: 300
  # "almost all the particles were crushed" = at least 90 % of the originals.
  crushed_min: 0.90
  # "approximately 20 % of the particles were crushed twice"; the range is 20 % ± about_rel.
  twice_about: 0.20
  # Groups compared in the C3/C4 tension note (docs/spec.md §4): the Weibull consequence of the
  # q3.00 crushed fraction for the stronger groups.
  tension_groups: [q3.75, q4.50, q5.00, q5.50]
C5:
  # "the curves overlapped" = smoothed curves within 5 % of the axial stress of the
  # unbreakable one (2.5x the 2 % resolution above: a separation one can see on Fig. 10).
  overlap_tol_ratio: 0.05
  # A separation must last 1 mm (20 output rows, a fifth of a diameter): not a stick-slip.
  persist_mm: 1.0
  # "overlapped in the early stage": at least the first 5 % of the shear (0.88 mm).
  early_fraction: 0.05
C9:
  # Signed curvature of the envelope (analysis/metrics.py envelope_curvature): the second
  # difference of peak tau against sigma, relative to the mean peak, per seed; negative =
  # bending down (flattening at high stress), as the paper's crushable envelopes do.
  # "showed as a straight line": the unbreakable curvature within +-0.02 of 0 (the ensemble
  # mean with its margin inside the band) — 2 % of the strength over the tested range, the
  # resolution Fig. 11 gives; outside it by more than the margin fails.
  linear_band: 0.02
C11:
  # "similar" final heights across axial stresses = spread (max − min) at most 20 % of the
  # mean final height change magnitude.
  similar_group: q5.50
  similar_max_rel_spread: 0.2
  # "the maximum height difference between different tests was 6.5 mm": about 6.5 mm.
  spread_group: q3.00
  spread_mm: 6.5
  # "the specimen height after shearing ... was similar to 7.2 mm": the magnitude of the final
  # height change at similar_group, averaged over the stresses, "about" (about_rel) 7.2 mm.
  similar_mm: 7.2
C12:
  # Figs. 13 and 14 "show the same pattern", both with their largest forces "±15° to the
  # z-axis" and small forces "in the horizontal direction": both are vertical sections, x–z
  # (along the shear) and y–z (across it); a horizontal x–y rose has no z-axis (docs/claims.md,
  # C12). Normal and tangential force in each. Summaries made before the y–z rose lack it: its
  # roses are then not measured, and the claim rests on x–z.
  roses: [[normal, xz], [tangential, xz], [normal, yz], [tangential, yz]]
  # "the contact force fabric ... was the same" at 0 %: f0 within 1 % and a within 0.01
  # (all groups start from the same specimen; only rounding may differ).
  identical_f0_rel: 0.01
  identical_a_abs: 0.01
C13:
  # "the higher the particle strength, the larger the contact force" (Figs. 13-14, whose
  # radius is the mean force per direction): the mean normal force between ORIGINAL
  # particles (both generation 0), at the snapshots after crushing can have acted (10 %,
  # 20 %). The mean over all contacts falls whenever fragments add contacts under the same
  # load, which would restate C2; the originals' contacts are not diluted that way.
  snapshot_fractions: [0.1, 0.2]
  measure: mean_normal_force_originals_N
C14:
  # Fig. 8: q0 = 5.5 MPa; "mainly along the diagonal ... and the shear surface" is said of
  # 150 and 200 kPa (at 250/300 kPa crushing "extended to the entire specimen").
  group: q5.50
  sigma_kPa: [150, 200]
  # "mainly along" read literally, which decides the verdict: most of the crush events, more
  # than half, lie in the bands (analysis.diagonal_band_mm / shear_band_mm: the lines pass
  # through the crushed particle, what Fig. 8 would show as "along the diagonal").
  mainly_min: 0.5
  # Shown beside it, not deciding: the events' enrichment in the bands over uniform spreading
  # (fraction observed / fraction of the section's area, about 27 % uniform) above 1 — the
  # weaker reading "more crushing there than elsewhere".
  enrichment_min: 1.0
  # Fewer events than this cannot show where crushing is concentrated.
  min_events: 20
