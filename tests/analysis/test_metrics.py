"""analysis.metrics on synthetic arrays whose answers are known in advance."""
from __future__ import annotations

import math

import numpy as np
import pytest

from analysis import metrics as m
from analysis import metrics

U = np.linspace(0, 17.6e-3, 353)   # [m], 0.05 mm rows


def test_smooth_window_and_identity():
    y = np.where(np.arange(len(U)) % 2 == 0, 1.0, 3.0)      # alternating 1, 3
    assert np.allclose(m.smooth(U, y, 0.0), y)
    s = m.smooth(U, y, 1.025e-3)                             # 21 rows: mean 2 ± 1/21
    assert np.all(np.abs(s[20:-20] - 2.0) <= 1 / 21 + 1e-12)


def test_peak_and_its_displacement():
    tau = 1e5 * np.exp(-((U - 6e-3) / 2e-3) ** 2)
    tp, up = m.peak(U, tau)
    assert tp == pytest.approx(1e5) and up == pytest.approx(6e-3, abs=1e-9)
    noisy = tau.copy()
    noisy[40] = 2e5                                         # one-row spike at 2 mm
    assert m.peak(U, noisy)[1] == pytest.approx(2e-3, abs=1e-9)
    assert m.peak(U, noisy, window=0.5e-3)[1] == pytest.approx(6e-3, abs=0.1e-3)


def test_residual_mean_over_last_fraction():
    tau = np.where(U >= 17.6e-3 * 0.9 - 1e-12, 7.0, 1.0)
    assert m.residual(U, tau, 0.1) == pytest.approx(7.0)
    assert m.residual(U, U, 1.0) == pytest.approx(U.mean())
    with pytest.raises(ValueError):
        m.residual(U, U, 0.0)


def test_stress_ratio():
    assert m.stress_ratio(150e3, 200e3) == pytest.approx(0.75)
    assert np.allclose(m.stress_ratio([1, 2], 2.0), [0.5, 1.0])


def test_separation_displacement():
    ref = 1e5 * np.ones_like(U)
    other = ref.copy()
    other[U > 5e-3] = 0.8e5
    sep = m.separation_displacement(U, ref, U, other, 0.1e5, persist=1e-3)
    assert sep == pytest.approx(U[U > 5e-3][0])
    blip = ref.copy()
    blip[100:105] = 0.5e5                                  # 0.2 mm excursion, comes back
    assert m.separation_displacement(U, ref, U, blip, 0.1e5, persist=1e-3) is None
    assert m.separation_displacement(U, ref, U, ref, 1.0) is None


def test_height_change_stats():
    dh = np.array([0.0, 1e-4, -2e-3, -1.5e-3])
    assert m.height_change_stats(dh) == {"final_m": -1.5e-3, "min_m": -2e-3, "max_m": 1e-4}


def test_onset_and_crushed_fractions():
    ev_u = np.array([3e-3, 1e-3, 2e-3])
    assert m.crushing_onset(ev_u) == 1e-3
    assert m.crushing_onset(ev_u, 2) == 2e-3
    assert m.crushing_onset(np.zeros(0)) is None
    gen = np.array([0, 0, 0, 1, 1, 1, 2])
    assert m.crushed_fraction(gen, 10) == pytest.approx(0.3)
    # originals 1, 2, 3 crush (children 11-14, 21-24, 31-34); two children of 1 and one of 2
    # crush (gen 1), and a grandchild (gen 2): two originals crushed twice
    parent = np.array([1, 2, 3, 11, 12, 21, 111])
    kids = np.array([[11, 12, 13, 14], [21, 22, 23, 24], [31, 32, 33, 34],
                     [111, 112, 113, 114], [121, 122, 123, 124], [211, 212, 213, 214],
                     [1111, 1112, 1113, 1114]])
    assert m.crushed_twice_fraction(parent, kids, gen, 10) == pytest.approx(0.2)


def test_counts_by_generation():
    assert m.counts_by_generation(np.array([0, 0, 1, 4, 4, 4])) == [2, 1, 0, 0, 3]
    assert m.counts_by_generation(np.array([0, 3, 3]), 4) == [1, 0, 0, 2]
    assert m.counts_by_generation(np.zeros(0, dtype=int), 4) == [0, 0, 0, 0]


def test_size_classes_full_grown_and_growing_fragments():
    d = np.array([5.0, 3.15, 1.98, 1.25, 0.79]) * 1e-3
    assert m.size_class_counts(d) == [1, 1, 1, 1, 1]
    birth = m.CHILD_BIRTH_RATIO * d[:-1]                   # children just born, one per parent class
    assert m.size_class_counts(birth) == [0, 1, 1, 1, 1]
    mid = 0.5 * (birth + d[1:])                            # half-grown
    assert m.size_class_counts(mid) == [0, 1, 1, 1, 1]
    assert m.size_class_counts(d * 1.01) == [1, 1, 1, 1, 1]


def test_expected_crushed_fraction_bounds_against_monte_carlo():
    rng = np.random.default_rng(1)
    mW, d_ratio = 3.3, 5.0 / 3.0
    Q = rng.uniform(1e6, 5e6, 20000)                       # any stress histories [Pa]
    F = lambda q0: np.mean(1 - np.exp(-d_ratio ** 3 * (Q / q0) ** mW))
    f3, f5 = F(3e6), F(5e6)
    b = m.expected_crushed_fraction_bounds(f3, 3e6, 5e6, mW)
    assert b["k"] == pytest.approx((3 / 5) ** 3.3) and b["kind"] == "lower bound"
    assert b["linear"] <= b["jensen"] <= f5
    # equal histories: the Jensen bound is exact
    Q[:] = 2.5e6
    assert m.expected_crushed_fraction_bounds(F(3e6), 3e6, 5e6, mW)["jensen"] == pytest.approx(F(5e6))


def test_envelope_fit_linear_and_curved():
    s = np.array([150e3, 200e3, 250e3, 300e3])
    e = m.envelope_fit(s, 10e3 + s * math.tan(math.radians(35)))
    assert e["friction_angle_deg"] == pytest.approx(35) and e["cohesion_Pa"] == pytest.approx(10e3)
    assert e["r2"] == pytest.approx(1) and e["rel_rms_residual"] == pytest.approx(0, abs=1e-12)
    assert e["quad_curvature"] == pytest.approx(0, abs=1e-9)
    tau = 0.8 * s - 2e-6 * (s - 150e3) ** 2                # concave
    e = m.envelope_fit(s, tau)
    assert e["quad_curvature"] == pytest.approx(-2e-6 * 150e3 ** 2 / tau.mean())
    res = tau - np.polyval(np.polyfit(s, tau, 1), s)
    assert e["rel_rms_residual"] == pytest.approx(np.sqrt(np.mean(res ** 2)) / tau.mean())
    assert math.isnan(m.envelope_fit(s[:2], tau[:2])["quad_curvature"])
    with pytest.raises(ValueError):
        m.envelope_fit([1e5, 1e5], [1, 2])


W, H = 0.088, 0.056


def test_band_membership_geometry():
    # the centre of an unsheared box lies on both diagonals and the shear plane
    d, p = m.band_membership(0.0, H / 2, 0.0, H, W, H / 2, 1e-3, 1e-3)
    assert d and p
    # a point on the diagonal (−W/2, 0)–(W/2 + u, H) of a sheared box, off the shear plane
    u = 0.0176
    x, z = -W / 2 + 0.25 * (W + u), 0.25 * H
    d, p = m.band_membership(x, z, u, H, W, H / 2, 1e-3, 1e-3)
    assert d and not p
    d, p = m.band_membership(0.0, 0.005, 0.0, H, W, H / 2, 1e-3, 1e-3)   # bottom centre
    assert not d and not p


def test_uniform_band_fractions_analytic():
    f = m.uniform_band_fractions(0.0, H, W, H / 2, 1e-9, 2.5e-3)
    assert f["shear_plane"] == pytest.approx(2 * 2.5e-3 / H, rel=0.02)
    assert f["diagonal"] == pytest.approx(0, abs=1e-3)
    # two diagonal bands of half-width b, each about 2b·length, crossing in the middle
    b = 1e-3
    f = m.uniform_band_fractions(0.0, H, W, H / 2, b, 0.0)
    L = math.hypot(W, H)
    assert f["diagonal"] == pytest.approx(2 * 2 * b * L / (W * H), rel=0.08)


def test_crush_spatial_distribution_uniform_vs_concentrated():
    rng = np.random.default_rng(2)
    n = 4000
    pos = np.column_stack([rng.uniform(-W / 2, W / 2, n), np.zeros(n), rng.uniform(0, H, n)])
    u = np.zeros(n)
    cu, ch = np.array([0.0, 0.0176]), np.array([H, H])
    r = m.crush_spatial_distribution(pos, u, W, H / 2, cu, ch, 2.5e-3, 2.5e-3)
    assert r["events"] == n and r["either"] == pytest.approx(r["uniform_either"], abs=0.03)
    assert r["enrichment_either"] == pytest.approx(1, abs=0.1)
    # all events on the shear plane
    pos[:, 2] = H / 2
    r = m.crush_spatial_distribution(pos, u, W, H / 2, cu, ch, 2.5e-3, 2.5e-3)
    assert r["shear_plane"] == 1.0 and r["enrichment_either"] > 3
    empty = m.crush_spatial_distribution(np.zeros((0, 3)), np.zeros(0), W, H / 2, cu, ch, 1e-3, 1e-3)
    assert empty["events"] == 0 and empty["either"] is None


def test_damping_work_fraction():
    # the walls did 2 J, damping took 0.1 J: 5 %
    assert m.damping_work_fraction({"wall_work": 2.0, "damping_work": -0.1}) == pytest.approx(0.05)
    # files from before the damping bookkeeping, and runs whose walls did no work
    assert m.damping_work_fraction({"wall_work": 2.0}) is None
    assert m.damping_work_fraction({"wall_work": 0.0, "damping_work": 0.0}) is None


def test_children_can_crush():
    # 5 mm originals: children are 5 · 4^(−1/3) = 3.150 mm
    d = np.array([4.0e-3, 5.0e-3, 4.5e-3])
    assert m.children_can_crush(d, 1.0e-3) is True       # the paper's d_lim
    assert m.children_can_crush(d, 3.2e-3) is False      # the default profile's cascade stop
    assert m.children_can_crush(d, 3.14e-3) is True
    assert m.children_can_crush(d, None) is None
    assert m.children_can_crush(np.array([]), 1e-3) is None


def test_first_step_crushes_and_the_onset_after_them():
    step = np.array([100, 100, 100, 101, 250])     # three at the first step of shear (100)
    u = np.array([0.0, 0.0, 0.0, 1e-7, 2e-3])
    assert m.first_step_crushes(step, 100) == 3
    assert m.later_crushing_onset(u, step, 100) == 1e-7
    assert m.later_crushing_onset(u, step, 100, min_events=2) == 2e-3
    assert m.first_step_crushes(step, 99) == 0
    assert m.later_crushing_onset(u[:3], step[:3], 100) is None


def test_sphere_slab_volume_sums_to_the_sphere():
    r = np.array([2.5e-3, 1.0e-3])
    zc = np.array([3.0e-3, 0.4e-3])
    edges = np.linspace(-5e-3, 10e-3, 7)
    total = sum(m.sphere_slab_volume(zc, r, a, b) for a, b in zip(edges[:-1], edges[1:]))
    assert total == pytest.approx(4 / 3 * math.pi * r ** 3, rel=1e-12)
    # a hemisphere above its centre plane
    assert m.sphere_slab_volume(zc[:1], r[:1], 3.0e-3, 9e-3)[0] == pytest.approx(2 / 3 * math.pi * r[0] ** 3)


def _cubic_lattice(a, nx, z0, nz):
    """Simple cubic lattice of touching spheres (diameter a), nx × nx columns centred on the axis."""
    c = (np.arange(nx) - (nx - 1) / 2) * a
    z = z0 + (np.arange(nz) + 0.5) * a
    X, Y, Z = np.meshgrid(c, c, z, indexing="ij")
    return np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])


def test_porosity_profile_of_a_lattice_and_of_a_stratified_stack():
    a = 5e-3
    x = _cubic_lattice(a, 12, 0.0, 8)                      # 60 × 60 × 40 mm, porosity 1 − π/6
    r = np.full(len(x), a / 2)
    p = m.porosity_profile(x, r, box_width=60e-3, layer=10e-3, margin=10e-3)
    assert len(p["porosity"]) == 4
    assert np.allclose(p["porosity"], 1 - math.pi / 6, atol=1e-12)
    assert p["interior_range"] == pytest.approx(0.0, abs=1e-12)
    # The two middle layers with spheres of 0.8 a at the same centres: porosity 1 − π·0.8³/6.
    r2 = np.where((x[:, 2] > 10e-3) & (x[:, 2] < 30e-3), 0.4 * a, a / 2)
    p2 = m.porosity_profile(x, r2, box_width=60e-3, layer=10e-3, margin=10e-3)
    assert np.allclose(p2["mid_height_m"], [5e-3, 15e-3, 25e-3, 35e-3])
    loose = 1 - math.pi * 0.8 ** 3 / 6
    assert np.allclose(p2["porosity"], [1 - math.pi / 6, loose, loose, 1 - math.pi / 6], atol=1e-12)
    assert p2["interior_range"] == pytest.approx(0.0, abs=1e-12)   # the wall layers are left out
    r3 = np.where((x[:, 2] > 10e-3) & (x[:, 2] < 20e-3), 0.4 * a, a / 2)
    p3 = m.porosity_profile(x, r3, box_width=60e-3, layer=10e-3, margin=10e-3)
    assert p3["interior_range"] == pytest.approx(loose - (1 - math.pi / 6), abs=1e-12)
    with pytest.raises(ValueError, match="margin"):
        m.porosity_profile(x, r, box_width=20e-3, layer=10e-3, margin=10e-3)


def test_collective_onset_leaves_out_first_step_and_children():
    # 300 originals, 1 % -> 3 originals; the first-step crushes and a child's crush do not count
    u = np.array([0.0, 0.0, 1e-3, 2e-3, 2.5e-3, 3e-3, 4e-3])
    gen = np.array([0, 0, 0, 1, 0, 0, 0])
    step = np.array([1, 1, 50, 60, 70, 80, 90])
    assert metrics.onset_count(300, 0.01) == 3 and metrics.onset_count(260, 0.01) == 3
    assert metrics.onset_count(3611, 0.01) == 37 and metrics.onset_count(50, 0.01) == 1
    assert metrics.collective_onset(u, gen, step, 1, 300, 0.01) == pytest.approx(3e-3)
    assert metrics.collective_onset(u, gen, step, 1, 100, 0.01) == pytest.approx(1e-3)
    assert metrics.collective_onset(u, gen, step, 1, 1000, 0.01) is None   # 10 needed, 4 came
    # the first event, context only: at the first step
    assert metrics.crushing_onset(u) == 0.0


def test_weakest_strength_ratio_is_the_weibull_quantile():
    # the weakest of 3,611 originals (5 mm, d0 = 3 mm, m = 3.3): about 5 % of q0; 1 %: 16 %
    assert metrics.weakest_strength_ratio(1 / 3611, 3.3, 5e-3, 3e-3) == pytest.approx(0.0525, abs=5e-4)
    assert metrics.weakest_strength_ratio(0.01, 3.3, 5e-3, 3e-3) == pytest.approx(0.156, abs=5e-4)
    # survival at that strength is 1 − fraction
    q = metrics.weakest_strength_ratio(0.05, 3.3, 5e-3, 3e-3)
    assert math.exp(-(5 / 3) ** 3 * q ** 3.3) == pytest.approx(0.95)


def test_weibull_crushed_fraction_inverts_the_weakest_strength_quantile():
    # every original of 5 mm sees the stress below which the weakest 5 % of strengths lie:
    # 5 % are expected to crush
    q = 5.5e6 * metrics.weakest_strength_ratio(0.05, 3.3, 5e-3, 3e-3)
    assert metrics.weibull_crushed_fraction(np.full(100, q), np.full(100, 5e-3), 5.5e6, 3.3, 3e-3) == \
        pytest.approx(0.05, rel=1e-12)
    # at Q = q0 and d = d0: 1 − 1/e; no stress: none; a mean over particles, not of stresses
    assert metrics.weibull_crushed_fraction(np.array([3e6]), np.array([3e-3]), 3e6, 3.3, 3e-3) == \
        pytest.approx(1 - math.exp(-1))
    mixed = metrics.weibull_crushed_fraction(np.array([0.0, 3e6]), np.array([3e-3, 3e-3]), 3e6, 3.3, 3e-3)
    assert mixed == pytest.approx((1 - math.exp(-1)) / 2)
    # against sampled Weibull strengths (the engine's law, docs/spec.md §2.2): crushed iff
    # q_lim = q0·(d/d0)^(−3/m)·(−ln U)^(1/m) ≤ Q; 200,000 draws, 4 sd of a binomial proportion
    rng = np.random.default_rng(5)
    Q = rng.uniform(0.5e6, 4e6, 200_000)
    d = rng.choice([5e-3, 3.15e-3], 200_000)
    q_lim = 5.5e6 * (d / 3e-3) ** (-3 / 3.3) * (-np.log(rng.uniform(1e-300, 1, 200_000))) ** (1 / 3.3)
    sampled = float(np.mean(q_lim <= Q))
    expected = metrics.weibull_crushed_fraction(Q, d, 5.5e6, 3.3, 3e-3)
    assert abs(sampled - expected) < 4 * math.sqrt(expected * (1 - expected) / len(Q))
    with pytest.raises(ValueError):
        metrics.weibull_crushed_fraction(np.zeros(0), np.zeros(0), 3e6, 3.3, 3e-3)


def test_mean_over_shear_is_the_displacement_mean_after_the_start():
    u = np.linspace(0.0, 10e-3, 101)            # evenly spaced rows, as the engine writes them
    y = 2.0 + 100.0 * u                          # linear: mean over [2, 10] mm is its midpoint value
    assert metrics.mean_over_shear(u, y, 2e-3) == pytest.approx(2.0 + 100.0 * 6e-3)
    y[50] = np.nan                               # a missing row is left out, not propagated
    kept = [v for x, v in zip(u, y) if x >= 2e-3 and np.isfinite(v)]
    assert metrics.mean_over_shear(u, y, 2e-3) == pytest.approx(sum(kept) / len(kept))
    assert metrics.mean_over_shear(u, y, 11e-3) is None
