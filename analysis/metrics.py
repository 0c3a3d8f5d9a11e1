"""Metrics of one shear run, as plain functions of numpy arrays (SI units throughout).

Every formula of the analysis lives here once; summarise.py applies them to a result file
and claims.py to the summaries. Inputs come from analysis.reader (docs/shear.md "HDF5
layout"): lengths in m, stresses in Pa, forces in N. Nothing here reads files.

Conventions (docs/shear.md, Geometry): x, y centred on the box axis, z up from the bottom
plate; the upper half moves in +x by the shear displacement u; the shear plane is the split
of the box at z = H/2 (H the box height, fixed by the apparatus, not the specimen height).
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np

# Particle diameters by generation [m] (docs/spec.md §2.3): 5.0 → 3.15 → 1.98 → 1.25 → 0.79 mm.
GENERATION_DIAMETERS = (5.0e-3, 3.15e-3, 1.98e-3, 1.25e-3, 0.79e-3)
# A fragment is born with (√6 − 2) of its parent's radius and grows to 4^(−1/3) of it
# (docs/spec.md §2.3); a particle caught mid-growth lies between those two sizes.
CHILD_BIRTH_RATIO = math.sqrt(6.0) - 2.0
# Margin below a class's birth size for its lower edge [-]: absorbs rounding of stored radii;
# small enough that full-grown fragments of the next class (10 % below the edge) stay out.
SIZE_CLASS_MARGIN = 0.02


# ----------------------------------------------------------------------------- curves
def smooth(u: np.ndarray, y: np.ndarray, window: float) -> np.ndarray:
    """Centred running mean of y over a displacement window [m] (same units as y).

    Series rows are equally spaced in displacement only nominally, so the window is in
    displacement, not in rows. window <= 0 returns y unchanged (a copy).
    """
    u = np.asarray(u, dtype=float)
    y = np.asarray(y, dtype=float)
    if window <= 0 or len(y) == 0:
        return y.copy()
    c = np.concatenate([[0.0], np.cumsum(y)])
    lo = np.searchsorted(u, u - window / 2, side="left")
    hi = np.searchsorted(u, u + window / 2, side="right")
    return (c[hi] - c[lo]) / (hi - lo)


def peak(u: np.ndarray, tau: np.ndarray, window: float = 0.0) -> tuple[float, float]:
    """Peak shear stress [Pa] and the displacement at which it occurs [m].

    Taken on the curve smoothed over `window` [m] (0: the raw curve), so that stick-slip
    noise of one output row does not decide the peak's position on a flat curve. The first
    maximum wins on ties.
    """
    if len(tau) == 0:
        raise ValueError("peak of an empty curve")
    s = smooth(u, tau, window)
    i = int(np.argmax(s))
    return float(s[i]), float(u[i])


def residual(u: np.ndarray, tau: np.ndarray, fraction: float = 0.1) -> float:
    """Residual shear stress [Pa]: the mean of tau over the last `fraction` of the
    displacement range (fraction 0.1 = the last 10 % of u_end − u_start)."""
    u = np.asarray(u, dtype=float)
    if len(u) == 0:
        raise ValueError("residual of an empty curve")
    if not 0 < fraction <= 1:
        raise ValueError(f"residual fraction must be in (0, 1], got {fraction}")
    start = u[-1] - fraction * (u[-1] - u[0])
    return float(np.mean(np.asarray(tau, dtype=float)[u >= start]))


def children_can_crush(original_diameters: np.ndarray, d_lim: float | None) -> bool | None:
    """Whether a first-generation child [m] can crush again: the largest child, the largest
    original's diameter × 4^(−1/3) (volume-conserving growth), exceeds d_lim [m]. None when
    d_lim or the originals are unknown. A profile may raise d_lim above the children's size
    to stop cascades (config/profiles/default.yaml); "crushed twice" is then undefined."""
    d = np.asarray(original_diameters, dtype=float)
    if d_lim is None or len(d) == 0:
        return None
    return bool(d.max() * 4.0 ** (-1.0 / 3.0) > d_lim)


def damping_work_fraction(crushing_summary: dict) -> float | None:
    """Share of the walls' work in shear [-] that local damping took: −W_damping / W_walls from
    a result's /crushing attributes (both J). None where a version-1 file lacks the damping
    bookkeeping (analysis/reader.py) or the walls did no work. Quasi-static shearing needs it small: the stress on
    the walls pays for damping as well as for friction and dilation."""
    w, d = crushing_summary.get("wall_work"), crushing_summary.get("damping_work")
    if w is None or d is None or not w:
        return None
    return float(-d / w)


def stress_ratio(tau, sigma):
    """Stress ratio tau/sigma [-] (both in Pa; arrays broadcast)."""
    return np.asarray(tau, dtype=float) / np.asarray(sigma, dtype=float)


def separation_displacement(u_ref: np.ndarray, tau_ref: np.ndarray, u: np.ndarray,
                            tau: np.ndarray, tolerance: float, window: float = 0.0,
                            persist: float = 0.0) -> float | None:
    """Displacement [m] at which curve (u, tau) leaves the reference curve (u_ref, tau_ref).

    Both curves are smoothed over `window` [m]; the reference is interpolated onto u. The
    separation is the first u where |tau − tau_ref| > tolerance [Pa] and stays so for at
    least `persist` [m] of displacement (a single noisy excursion is not a separation).
    None when the curves never separate.
    """
    s = smooth(u, tau, window)
    r = np.interp(u, u_ref, smooth(u_ref, tau_ref, window))
    out = np.abs(s - r) > tolerance
    u = np.asarray(u, dtype=float)
    n = len(u)
    i = 0
    while i < n:
        if not out[i]:
            i += 1
            continue
        j = i
        while j + 1 < n and out[j + 1]:
            j += 1
        # A run that reaches the end of the curve counts: it never came back.
        if u[j] - u[i] >= persist or j == n - 1:
            return float(u[i])
        i = j + 1
    return None


def height_change_stats(dh: np.ndarray) -> dict:
    """Final, minimum and maximum height change [m] (negative = contraction)."""
    dh = np.asarray(dh, dtype=float)
    return {"final_m": float(dh[-1]), "min_m": float(dh.min()), "max_m": float(dh.max())}


# --------------------------------------------------------------------------- specimen
def sphere_slab_volume(zc: np.ndarray, r: np.ndarray, za: float, zb: float) -> np.ndarray:
    """Volume [m³] of each sphere (centre height zc, radius r) between the planes z = za and
    z = zb: the difference of two spherical-segment volumes, π·(r²t − t³/3) at t = plane − zc."""
    zc, r = np.asarray(zc, dtype=float), np.asarray(r, dtype=float)
    a = np.clip(za - zc, -r, r)
    b = np.clip(zb - zc, -r, r)
    return np.pi * ((r ** 2 * b - b ** 3 / 3) - (r ** 2 * a - a ** 3 / 3))


def porosity_profile(x: np.ndarray, r: np.ndarray, box_width: float, layer: float,
                     margin: float) -> dict:
    """Porosity of horizontal layers of the specimen's interior, to see whether it is uniform.

    The column runs from the bottom plate (z = 0) to the top of the highest particle and is cut
    into equal layers about `layer` [m] thick; laterally it keeps the particles whose centres lie
    at least `margin` [m] inside the side walls (|x|, |y| ≤ W/2 − margin; the box at rest, u = 0),
    away from the walls' own ordering. Each layer's solid volume is exact for the spheres it
    keeps (sphere_slab_volume); spheres straddling the lateral window count wholly in or out,
    which is unbiased for a homogeneous packing. Returns the layers' mid heights [m], porosities
    [-], and the range (max − min) over the interior layers, i.e. without the layer on the
    bottom plate and the one under the platen, whose wall ordering makes them looser."""
    x, r = np.asarray(x, dtype=float), np.asarray(r, dtype=float)
    top = float(np.max(x[:, 2] + r))
    n = max(1, int(round(top / layer)))
    edges = np.linspace(0.0, top, n + 1)
    half = box_width / 2 - margin
    if half <= 0:
        raise ValueError(f"porosity_profile: margin {margin} m leaves no interior in a {box_width} m box")
    keep = (np.abs(x[:, 0]) <= half) & (np.abs(x[:, 1]) <= half)
    area = (2 * half) ** 2
    por = [1.0 - float(np.sum(sphere_slab_volume(x[keep, 2], r[keep], za, zb))) / (area * (zb - za))
           for za, zb in zip(edges[:-1], edges[1:])]
    inner = por[1:-1] if len(por) > 2 else por
    return {"mid_height_m": (0.5 * (edges[:-1] + edges[1:])).tolist(), "porosity": por,
            "interior_range": float(max(inner) - min(inner))}


# --------------------------------------------------------------------------- crushing
def crushing_onset(event_u: np.ndarray, min_events: int = 1) -> float | None:
    """Shear displacement [m] at which the `min_events`-th crush event happened (events in
    the order they happened, as the engine writes them); None if there are fewer."""
    event_u = np.asarray(event_u, dtype=float)
    if len(event_u) < min_events:
        return None
    return float(np.sort(event_u)[min_events - 1])


def mean_over_shear(u: np.ndarray, y: np.ndarray, start: float) -> float | None:
    """Mean of a series column over its rows at u >= start [m] (after the ramp): the rows are
    evenly spaced in displacement, so this is the mean over the displacement; None if no row."""
    u, y = np.asarray(u, dtype=float), np.asarray(y, dtype=float)
    keep = (u >= start) & np.isfinite(y)
    return float(y[keep].mean()) if keep.any() else None


def first_step_crushes(event_step: np.ndarray, first_shear_step: int) -> int:
    """Crush events [-] at the first step of shear (step <= first_shear_step): particles
    already above their strength when crushing turns on after an unbreakable consolidation.
    They pin the crushing onset at 0 mm whatever the shear does afterwards."""
    return int(np.count_nonzero(np.asarray(event_step) <= first_shear_step))


def later_crushing_onset(event_u: np.ndarray, event_step: np.ndarray, first_shear_step: int,
                         min_events: int = 1) -> float | None:
    """crushing_onset [m] of the events after the first step of shear (context for the
    onset claims, beside collective_onset)."""
    later = np.asarray(event_step) > first_shear_step
    return crushing_onset(np.asarray(event_u, dtype=float)[later], min_events)


def onset_count(original_count: int, fraction: float) -> int:
    """Originals [-] that must have crushed for the collective onset: ceil(fraction · N0), at
    least 1 (a specimen of 260 originals at 1 % needs 3)."""
    if not 0 < fraction < 1:
        raise ValueError(f"onset fraction must be in (0, 1), got {fraction}")
    return max(1, math.ceil(fraction * original_count - 1e-9))


def collective_onset(event_u: np.ndarray, event_generation: np.ndarray, event_step: np.ndarray,
                     first_shear_step: int, original_count: int, fraction: float) -> float | None:
    """The crushing onset [m]: the shear displacement at which onset_count(N0, fraction)
    originals have crushed, the crushes at the first step of shear left out (they were above
    their strength before the shear began). Collective, so that the weakest one of thousands
    of Weibull strengths does not decide it (config/claims.yaml `analysis.onset_fraction`).
    None when fewer originals crushed."""
    keep = (np.asarray(event_generation) == 0) & (np.asarray(event_step) > first_shear_step)
    return crushing_onset(np.asarray(event_u, dtype=float)[keep], onset_count(original_count, fraction))


def weakest_strength_ratio(fraction: float, m: float, d: float, d0: float) -> float:
    """Strength [in units of q0] below which the weakest `fraction` of particles of size d lie
    under Weibull survival exp(−(d/d0)³·(q/q0)^m): (d0/d)^(3/m)·(−ln(1 − fraction))^(1/m)."""
    return (d0 / d) ** (3.0 / m) * (-math.log1p(-fraction)) ** (1.0 / m)


def weibull_crushed_fraction(q_max: np.ndarray, diameter: np.ndarray, q0: float, m: float,
                             d0: float) -> float:
    """Expected fraction [-] of originals crushed by stress histories Q_i [Pa] (each particle's
    largest octahedral shear stress) under Weibull survival exp(−(d/d0)³·(Q_i/q0)^m): the mean
    over particles of 1 − exp(−(d_i/d0)³·(Q_i/q0)^m); q0 [Pa], d and d0 [m]. On an unbreakable
    specimen's histories, what a group of strength q0 would crush without cascades."""
    q = np.asarray(q_max, dtype=float)
    if q.size == 0:
        raise ValueError("no stress histories")
    x = (np.asarray(diameter, dtype=float) / d0) ** 3 * (q / q0) ** m
    return float(np.mean(-np.expm1(-x)))


def crushed_fraction(event_generation: np.ndarray, original_count: int) -> float:
    """Fraction [-] of the original particles crushed (at least once): crush events whose
    parent is of generation 0, over the original count (each original crushes at most once,
    since it is replaced)."""
    if original_count <= 0:
        raise ValueError("original particle count must be positive")
    return float(np.count_nonzero(np.asarray(event_generation) == 0)) / original_count


def crushed_fraction_by(event_u: np.ndarray, event_generation: np.ndarray, original_count: int,
                        u: float) -> float:
    """Fraction [-] of the originals crushed by shear displacement u [m] (events at u or
    before it; u is matched to a relative 1e-9 so that a snapshot's own events count)."""
    before = np.asarray(event_u, dtype=float) <= u * (1.0 + 1e-9) + 1e-15
    return crushed_fraction(np.asarray(event_generation)[before], original_count)


def crushed_twice_fraction(parent_id: np.ndarray, child_ids: np.ndarray,
                           event_generation: np.ndarray, original_count: int) -> float:
    """Fraction [-] of the original particles crushed twice: originals at least one of
    whose children (generation 1) crushed in turn. Lineage from the generation-0 events'
    child ids; a generation-1 event whose parent is not found there is counted on its own
    (it cannot share an ancestor with a known one)."""
    gen = np.asarray(event_generation)
    child_ids = np.asarray(child_ids).reshape(-1, 4)
    ancestor = {}
    for pid, kids in zip(np.asarray(parent_id)[gen == 0], child_ids[gen == 0]):
        for k in kids:
            ancestor[int(k)] = int(pid)
    seen = {ancestor.get(int(p), ("orphan", int(p))) for p in np.asarray(parent_id)[gen == 1]}
    return len(seen) / original_count


def counts_by_generation(generation: np.ndarray, n: int = len(GENERATION_DIAMETERS)) -> list[int]:
    """Counts of entries per generation 0..n−1 (particles by their generation, or crush
    events by their parent's generation); anything beyond n−1 is added to the last bin."""
    g = np.clip(np.asarray(generation, dtype=np.int64), 0, n - 1)
    return np.bincount(g, minlength=n)[:n].astype(int).tolist()


def size_class_edges(diameters: Sequence[float] = GENERATION_DIAMETERS) -> np.ndarray:
    """Lower edges [m] of the size classes centred on the generation diameters (descending).

    Class k ≥ 1 starts at the size a fragment of that class has at birth, (√6 − 2)·d_(k−1),
    less SIZE_CLASS_MARGIN: a fragment still growing towards its class size (radius ramp,
    docs/spec.md §2.3) counts in its class, and a full-grown fragment of the next class
    (4^(−1/3)·d_k ≈ 0.40·d_(k−1), below 0.44·d_(k−1)) in the next. Class 0 (the originals,
    which never grow) starts at the geometric mean of d_0 and d_1; the last class reaches 0.
    """
    d = np.asarray(diameters, dtype=float)
    edges = np.zeros(len(d))
    if len(d) > 1:
        edges[0] = math.sqrt(d[0] * d[1])
        edges[1:-1] = CHILD_BIRTH_RATIO * d[:-2] * (1 - SIZE_CLASS_MARGIN)
    return edges


def size_class_counts(diameters: np.ndarray,
                      classes: Sequence[float] = GENERATION_DIAMETERS) -> list[int]:
    """Number of particles per size class (classes: nominal diameters [m], descending);
    diameters [m] of the particles, e.g. 2·r of the final particles. Edges: size_class_edges."""
    edges = size_class_edges(classes)
    d = np.asarray(diameters, dtype=float).reshape(-1, 1)
    # class index = number of lower edges above the diameter
    idx = np.sum(d < edges[None, :], axis=1)
    return np.bincount(idx, minlength=len(classes)).astype(int).tolist()


def expected_crushed_fraction_bounds(fraction_ref: float, q0_ref: float, q0: float,
                                     m: float) -> dict:
    """What Weibull strengths imply for group q0 from the crushed fraction [-] measured
    at q0_ref (q0 and q0_ref in one unit, e.g. MPa: only their ratio enters), were the stress
    histories Q_i the same in both groups (docs/spec.md §4 note).

    With survival exp(−(d/d0)³·(Q_i/q0)^m) every exponent scales by k = (q0_ref/q0)^m.
    - 'linear': k·F_ref, the bound of docs/spec.md §4 (1 − e^(−x) is concave in x);
    - 'jensen': 1 − (1 − F_ref)^k, sharper: y ↦ 1 − (1 − y)^k is convex for k < 1, so the
      mean over particles is at least its value at the mean crushed probability F_ref
      (equality when all originals see the same Q). For k > 1 (q0 < q0_ref) both are upper
      bounds instead; 'kind' says which.
    """
    k = (q0_ref / q0) ** m
    return {"k": k, "linear": min(1.0, k * fraction_ref),
            "jensen": 1.0 - (1.0 - fraction_ref) ** k,
            "kind": "lower bound" if k <= 1 else "upper bound"}


# ---------------------------------------------------------------------------- envelope
def envelope_fit(sigma: Sequence[float], tau: Sequence[float]) -> dict:
    """Mohr–Coulomb fit tau = c + sigma·tan(phi) of peak shear stress [Pa] against normal
    stress [Pa] (least squares).

    Returns friction_angle_deg [deg], cohesion_Pa [Pa], r2 [-] and two curvature measures:
    - rel_rms_residual [-]: RMS residual of the linear fit over the mean tau. This is the
      measure the claims use ("linear" = small; it is 0 for collinear points);
    - quad_curvature [-]: the quadratic coefficient c2 of tau = c0 + c1·s + c2·s² times the
      squared stress range over the mean tau, i.e. how far the parabola bends away from its
      chord across the tested range, relative to the strength (negative = concave,
      flattening at high stress). NaN with fewer than 3 distinct stresses.
    """
    s = np.asarray(sigma, dtype=float)
    t = np.asarray(tau, dtype=float)
    if len(s) < 2 or len(np.unique(s)) < 2:
        raise ValueError("an envelope needs at least two distinct normal stresses")
    slope, intercept = np.polyfit(s, t, 1)
    fit = intercept + slope * s
    ss_res = float(np.sum((t - fit) ** 2))
    ss_tot = float(np.sum((t - t.mean()) ** 2))
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0 else 1.0
    out = {"friction_angle_deg": math.degrees(math.atan(slope)), "cohesion_Pa": float(intercept),
           "r2": r2, "rel_rms_residual": math.sqrt(ss_res / len(s)) / abs(t.mean()),
           "quad_curvature": float("nan"), "points": len(s)}
    if len(np.unique(s)) >= 3:
        c2 = np.polyfit(s, t, 2)[0]
        out["quad_curvature"] = float(c2 * (s.max() - s.min()) ** 2 / abs(t.mean()))
    return out


# ---------------------------------------------------------------- spatial distribution
def _segment_distance(px, pz, ax, az, bx, bz):
    """Distance [m] from points (px, pz) to the segment a–b in the x–z plane."""
    dx, dz = bx - ax, bz - az
    t = np.clip(((px - ax) * dx + (pz - az) * dz) / (dx * dx + dz * dz), 0.0, 1.0)
    return np.hypot(px - (ax + t * dx), pz - (az + t * dz))


def band_membership(x, z, u, height, width, split_z, band, shear_band):
    """Which points (x, z) [m] lie near the box diagonals and near the shear plane.

    The box at shear displacement u [m] is the lower half x ∈ [−W/2, W/2] below split_z and
    the upper half shifted by u above it, up to the specimen height [m]; its diagonals in the
    x–z section join the extreme corners (−W/2, 0)–(W/2 + u, height) and
    (W/2, 0)–(−W/2 + u, height). A point is on a diagonal if within `band` [m] of either,
    on the shear plane if |z − split_z| ≤ shear_band [m]. Arrays broadcast.
    Returns (on_diagonal, on_shear_plane) boolean arrays.
    """
    x, z, u, h = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (x, z, u, height)))
    w2 = width / 2
    d1 = _segment_distance(x, z, -w2, 0.0, w2 + u, h)
    d2 = _segment_distance(x, z, w2, 0.0, -w2 + u, h)
    return (np.minimum(d1, d2) <= band), (np.abs(z - split_z) <= shear_band)


def uniform_band_fractions(u, height, width, split_z, band, shear_band, n=200) -> dict:
    """Fractions [-] of the specimen's x–z section (the sheared box at displacement u [m],
    filled to `height` [m]) within the diagonal band, the shear-plane band and either:
    what uniformly spread crush events would show. Midpoint rule on n×n cells per half."""
    fr = (np.arange(n) + 0.5) / n
    xs = -width / 2 + fr * width
    lo_z, hi_z = fr * split_z, split_z + fr * max(height - split_z, 0.0)
    X = np.concatenate([np.repeat(xs, n), np.repeat(xs + u, n)])
    Z = np.concatenate([np.tile(lo_z, n), np.tile(hi_z, n)])
    # cell areas: the two halves have different heights
    A = np.concatenate([np.full(n * n, split_z), np.full(n * n, max(height - split_z, 0.0))])
    diag, plane = band_membership(X, Z, u, height, width, split_z, band, shear_band)
    tot = A.sum()
    return {"diagonal": float(A[diag].sum() / tot), "shear_plane": float(A[plane].sum() / tot),
            "either": float(A[diag | plane].sum() / tot)}


def crush_spatial_distribution(position: np.ndarray, event_u: np.ndarray, width: float,
                               split_z: float, curve_u: np.ndarray, curve_height: np.ndarray,
                               band: float, shear_band: float, u_grid: int = 12) -> dict:
    """Where crush events happened relative to the box diagonals and the shear plane.

    position E×3 [m] and shear displacement event_u [m] of each event; the specimen height at
    the event is interpolated from the series (curve_u [m], curve_height [m]). Returns the
    observed fractions of events in each band ('diagonal', 'shear_plane', 'either') and the
    fractions uniformly spread events would have at the same displacements ('uniform_*':
    uniform_band_fractions evaluated on u_grid displacements and interpolated), their ratio
    'enrichment_either' (> 1 = concentrated there), the event count and the band widths [m].
    """
    position = np.asarray(position, dtype=float).reshape(-1, 3)
    event_u = np.asarray(event_u, dtype=float)
    out = {"events": int(len(event_u)), "band_m": band, "shear_band_m": shear_band}
    if len(event_u) == 0:
        for k in ("diagonal", "shear_plane", "either"):
            out[k] = out["uniform_" + k] = None
        out["enrichment_either"] = None
        return out
    h = np.interp(event_u, curve_u, curve_height)
    diag, plane = band_membership(position[:, 0], position[:, 2], event_u, h, width,
                                  split_z, band, shear_band)
    grid = np.linspace(event_u.min(), event_u.max(), u_grid) if np.ptp(event_u) > 0 else event_u[:1]
    uni = [uniform_band_fractions(g, float(np.interp(g, curve_u, curve_height)), width,
                                  split_z, band, shear_band) for g in grid]
    for k, mask in (("diagonal", diag), ("shear_plane", plane), ("either", diag | plane)):
        out[k] = float(mask.mean())
        out["uniform_" + k] = float(np.mean(np.interp(event_u, grid, [p[k] for p in uni])))
    out["enrichment_either"] = out["either"] / out["uniform_either"]
    return out


def start_of_shear(u: np.ndarray, tau: np.ndarray, sigma: float, event_u: np.ndarray,
                   event_generation: np.ndarray, event_position: np.ndarray, width: float,
                   split_z: float, band: float, stress_window: float = 0.1e-3,
                   crush_window: float = 0.5e-3) -> dict:
    """How the shear starts (docs/protocol.md §2, "A smooth start"): the largest tau/sigma [-] of the
    series rows up to stress_window [m] (an impulsive start overshoots the later peak there),
    and of the originals' crushes up to crush_window [m] the count and the share at the upper
    box's trailing wall (centre above split_z [m] and within band [m] of x = -width/2 + u),
    with the share uniformly spread crushes would have there (band/width of the upper half)."""
    u = np.asarray(u, dtype=float)
    early = u <= stress_window
    out = {"stress_window_m": stress_window, "crush_window_m": crush_window,
           "max_ratio_in_window": float(np.max(np.asarray(tau)[early]) / sigma) if np.any(early) else None}
    eu = np.asarray(event_u, dtype=float)
    pos = np.asarray(event_position, dtype=float).reshape(-1, 3)
    pick = (eu <= crush_window) & (np.asarray(event_generation) == 0)
    n = int(np.count_nonzero(pick))
    at_wall = (pos[pick, 2] > split_z) & (pos[pick, 0] < -0.5 * width + eu[pick] + band)
    out.update({"crushes_in_window": n, "band_m": band,
                "trailing_wall_share": float(at_wall.mean()) if n else None,
                "uniform_trailing_wall_share": None if not n else float(
                    np.mean(pos[pick, 2] > split_z) * band / width)})
    return out
