# Thresholds of the claims checker (analysis/claims.py; definitions in docs/claims.md).
# Chosen from the paper's words (SPEC §4, paper §3) BEFORE any breakable result existed, and
# not to be tuned to results: a failing claim is a finding. The workflow copies this file
# into the manifest's "claims" dict; the checker falls back to this file when it is absent.
# Units are in the key names.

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
  # "particles started to crush" = the first crush event.
  onset_events: 1
  # A crush event is "along" a line if the line passes through the crushed particle: its
  # centre within one original particle radius (2.5 mm) of the box diagonal / shear plane.
  diagonal_band_mm: 2.5
  shear_band_mm: 2.5
  # Porosity profile of the consolidated specimen (summaries' "specimen"): horizontal layers
  # 1.4 largest-particle diameters thick (7 mm in the paper's box: 8 layers over 56 mm, thick
  # enough to average out the layering of spheres), in the interior 2 diameters from the side
  # walls, where the walls' own ordering has faded. Reported, not a verdict.
  porosity_layer_diameters: 1.4
  porosity_margin_diameters: 2.0

tolerances:
  # Ordering claims ("X falls as q0 rises") allow a step against the trend of at most 2 % of
  # the larger value: SPEC §2.4's rate-independence tolerance on tau/sigma, i.e. differences
  # the runs do not resolve as quasi-static.
  rel_order: 0.02
  # Height orderings: 0.1 mm, 2 % of a particle diameter, below what Fig. 12 can show.
  height_abs_mm: 0.1
  # Displacement orderings (onsets, separations): 0.1 mm = two output rows.
  displacement_abs_mm: 0.1
  # "close to" a displacement = within 10 % of the total shear displacement (1.76 mm of
  # 17.6 mm, a third of a particle diameter).
  close_fraction_of_displacement: 0.1
  # "about X" = within ±50 % of X (so "about 20 %" = 10–30 %).
  about_rel: 0.5
  # Anisotropy a orderings: 0.02, the statistical resolution of a second-order fit to a few
  # thousand contacts (≈ sqrt(2/C) for C ≈ 5000).
  anisotropy_abs: 0.02

run_checks:
  # A run whose servo did not hold the axial stress did not test the stated stress. Issue 3
  # aims at a mean |sigma - sigma_target| / sigma_target under 1 %; 5 % is five times that
  # aim, a gross failure (a breakable run at local damping 0.1 reached 50 %). Runs above it
  # are listed in claims.md and every verdict that used them is marked; verdicts are not
  # changed, so that nothing is hidden.
  servo_mean_abs_deviation_max: 0.05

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
  # Groups compared in the C3/C4 tension note (SPEC §4): the Weibull consequence of the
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
  # "the strength envelope showed as a straight line": RMS residual of the linear fit at
  # most 2 % of the mean peak stress (the same resolution as rel_order).
  linear_max_rel_rms: 0.02
  # "an obvious nonlinear relationship ... more serious for smaller q0": the weakest group's
  # residual above the linearity bound, and the residual not falling as q0 falls by more
  # than a quarter of that bound.
  order_abs: 0.005
C11:
  # "similar" final heights across axial stresses = spread (max − min) at most 20 % of the
  # mean final height change magnitude.
  similar_group: q5.50
  similar_max_rel_spread: 0.2
  # "the maximum height difference between different tests was 6.5 mm": about 6.5 mm.
  spread_group: q3.00
  spread_mm: 6.5
C12:
  # Figs. 13 and 14 "show the same pattern": normal and tangential force, both projections.
  roses: [[normal, xz], [tangential, xz], [normal, xy], [tangential, xy]]
  # "the contact force fabric ... was the same" at 0 %: f0 within 1 % and a within 0.01
  # (all groups start from the same specimen; only rounding may differ).
  identical_f0_rel: 0.01
  identical_a_abs: 0.01
C13:
  # "the higher the particle strength, the larger the contact force": mean normal contact
  # force (particle pairs) at the snapshots after crushing can have acted (10 %, 20 %).
  snapshot_fractions: [0.1, 0.2]
C14:
  # Fig. 8: q0 = 5.5 MPa; "mainly along the diagonal ... and the shear surface" is said of
  # 150 and 200 kPa (at 250/300 kPa crushing "extended to the entire specimen").
  group: q5.50
  sigma_kPa: [150, 200]
  # "mainly" = more than half of the events (pooled over those runs) on a diagonal or the
  # shear plane, where uniformly spread events would put about 27 %.
  majority: 0.5
  # Fewer events than this cannot show where crushing is concentrated.
  min_events: 20
