"""The claims checker on synthetic ensembles: a world built to pass every claim, with and
without seed scatter; one mutation per part of every claim built to fail it (every seed,
under seed scatter, five seeds) and the same mutation on half of the seeds (inconclusive);
thresholds with and without scatter on both sides of the t-test's critical value; censored
values; Holm's family; the power statement; seed mixing, run gating and the report. Every
test asserts on verdicts. The error rates of the algebra are measured in test_calibration.py."""
from __future__ import annotations

import copy
import json
import math

import numpy as np
import pytest

import synthetic_runs as synth
from synthetic_runs import D, U, find, find_all, world
from analysis import claims
from analysis.claims import Comparison, Part, check, judge, load_config

CFG = load_config()
IDS = [f"C{i}" for i in range(1, 15)]


def verdicts(runs, cfg=CFG):
    return {e["id"]: e for e in check(runs, cfg)["claims"]}


def parts_of(e):
    return {p["name"]: p["verdict"] for p in e["parts"]}


def test_config_has_every_section_the_checker_reads():
    for key in ("C3", "C4", "C5", "C9", "C11", "C12", "C13", "C14", "ensemble", "run_checks"):
        assert key in CFG
    assert CFG["analysis"]["onset_fraction"] == 0.01 and CFG["ensemble"]["alpha"] == 0.025
    assert CFG["ensemble"]["fallback_sd"] == {}     # no scatter measured: one seed is inconclusive


def test_a_passing_world_with_seed_scatter_passes_every_part_of_every_claim():
    """Five seeds, independent noise on peak, height, crushed fractions and onset of every
    run (a tenth of the scatter of synthetic_runs.NOISE: C9's straight-envelope band of ±0.02
    in curvature needs peak ratios within about 0.001): every statement is shown by a t-test."""
    v = verdicts(noisy_world(scale=0.1))
    assert {k: e["verdict"] for k, e in v.items()} == {k: "pass" for k in IDS}
    methods = {c["method"] for e in v.values() for p in e["parts"] for c in p["comparisons"]}
    assert "t-test" in methods


def test_passing_world_passes_every_part_of_every_claim():
    v = verdicts(world())
    assert {k: e["verdict"] for k, e in v.items()} == {k: "pass" for k in IDS}
    for e in v.values():
        assert all(p["verdict"] == "pass" for p in e["parts"]), e["id"]
        assert e["paper_words"] and e["paper"] and e["ours"] and e["figures"][0].startswith("fig")
        assert e["seeds_agree"] == [3, 3]


# ------------------------------------------------------------- one failure per part
def each(runs, group, sigma):
    return find_all(runs, group, sigma)


def m_c1_displacement(runs):
    for r in each(runs, "q3.75", 250.0):
        tot = np.asarray(r.s["curves"]["crush_events_total"])
        half = np.searchsorted(U, D / 2, side="right") - 1
        tot[half:] = tot[half]                     # nothing crushes in the second half
        r.s["curves"]["crush_events_total"] = tot.tolist()
        r.s["crushing"]["events"] = int(tot[-1])


def m_c1_stress(runs):
    for r, lower in zip(each(runs, "q3.75", 300.0), each(runs, "q3.75", 150.0)):
        n = lower.s["crushing"]["events"] // 2
        r.s["crushing"]["events"] = n
        r.s["curves"]["crush_events_total"] = np.round(np.linspace(0, n, len(U))).astype(int).tolist()


def m_c2(runs):
    for r, w in zip(each(runs, "q5.50", 200.0), each(runs, "q4.50", 200.0)):
        r.s["crushing"]["events"] = w.s["crushing"]["events"] * 2


def m_c3(runs):
    for r in each(runs, "q5.00", 300.0):
        r.s["crushing"]["crushed_fraction"] = 0.15


def m_c4_almost_all(runs):
    for r in each(runs, "q3.00", 250.0):
        r.s["crushing"]["crushed_fraction"] = 0.6


def m_c4_twice(runs):
    for r in each(runs, "q3.00", 250.0):
        r.s["crushing"]["crushed_twice_fraction"] = 0.45


def m_c4_more(runs):
    for r in each(runs, "q3.00", 300.0):
        r.s["crushing"]["crushed_twice_fraction"] = 0.15


def m_c5_early(runs):
    for r in each(runs, "q3.00", 200.0):
        r.s["curves"]["shear_stress_Pa"] = (0.5 * np.asarray(r.s["curves"]["shear_stress_Pa"])).tolist()


def m_c5_order(runs):
    # the strongest group's curve leaves the reference before the weakest's
    for r, weak, ref in zip(each(runs, "q5.50", 250.0), each(runs, "q3.00", 250.0), each(runs, "unbreakable", 250.0)):
        on = weak.s["crushing"]["onset_displacement_m"] - 0.5e-3
        tau_ref = np.asarray(ref.s["curves"]["shear_stress_Pa"])
        r.s["curves"]["shear_stress_Pa"] = np.where(U > on, tau_ref[np.searchsorted(U, on)] * 0.7, tau_ref).tolist()
        r.s["crushing"]["onset_displacement_m"] = on


def m_c5_where(runs):
    for r in each(runs, "q4.50", 150.0):
        r.s["crushing"]["onset_displacement_m"] = 0.2e-3    # crushing long before the separation


def m_c6(runs):
    for r, u in zip(each(runs, "q5.50", 200.0), each(runs, "unbreakable", 200.0)):
        r.s["peak"]["ratio"] = u.s["peak"]["ratio"] * 1.1


def m_c7(runs):
    for r in each(runs, "q4.50", 250.0):
        r.s["peak"]["displacement_m"] = 15e-3


def m_c8_onset(runs):
    for r in each(runs, "q3.75", 300.0):
        r.s["crushing"]["onset_displacement_m"] = 5e-3


def m_c8_overlap(runs):
    # q5.50 at 300 kPa follows the unbreakable curve until late (12-14 mm, by seed), then
    # drops: the overlap grows with stress, and the separation is measured, not censored
    for r, u in zip(each(runs, "q5.50", 300.0), each(runs, "unbreakable", 300.0)):
        tau = np.asarray(u.s["curves"]["shear_stress_Pa"])
        late = (12.0 + 0.5 * (r.seed % 5)) * 1e-3
        r.s["curves"]["shear_stress_Pa"] = np.where(U > late, 0.8 * tau, tau).tolist()


def m_c9_linear(runs):
    for r in each(runs, "unbreakable", 200.0):
        r.s["peak"]["tau_Pa"] *= 1.1


def m_c9_down(runs):
    # the weakest envelope bends UP (the old RMS residual accepted this)
    for s, f in zip(synth.SIGMAS, (1.6, 1.0, 1.0, 1.6)):
        for r in each(runs, "q3.00", s):
            r.s["peak"]["tau_Pa"] *= f


def m_c9_order(runs):
    # the strongest breakable group bends down more than the weakest
    for s, f in zip(synth.SIGMAS, (0.4, 1.6, 1.6, 0.4)):
        for r in each(runs, "q5.50", s):
            r.s["peak"]["tau_Pa"] *= f


def m_c10_contract(runs):
    for r in each(runs, "unbreakable", 150.0):
        r.s["height_change"]["final_m"] = 1.5e-3


def m_c10_q0(runs):
    for r in each(runs, "q5.50", 250.0):
        r.s["height_change"]["final_m"] = -12e-3


def m_c10_stress(runs):
    for r in each(runs, "q3.75", 300.0):
        r.s["height_change"]["final_m"] = -5e-3


def m_c11_similar(runs):
    for r in each(runs, "q5.50", 300.0):
        r.s["height_change"]["final_m"] = -9.5e-3


def m_c11_paper(runs):
    for s in synth.SIGMAS:
        for r in each(runs, "q5.50", s):
            r.s["height_change"]["final_m"] = -2.0e-3 - s * 1e-9


def m_c11_spread(runs):
    for s in synth.SIGMAS:
        for r in each(runs, "q3.00", s):
            r.s["height_change"]["final_m"] = -8e-3 - s * 1e-8


def m_c12_falls(runs):
    for r in each(runs, "q3.75", 200.0):
        r.s["snapshots"][2]["anisotropy"]["normal"]["xz"]["a"] = 0.35


def m_c12_identical(runs):
    for r in each(runs, "q4.50", 300.0):
        r.s["snapshots"][0]["anisotropy"]["tangential"]["xz"]["f0_N"] *= 1.2


def m_c12_crushing(runs):
    for r in each(runs, "q3.00", 150.0):
        r.s["snapshots"][2]["anisotropy"]["normal"]["xz"]["a"] = 0.29


def m_c13(runs):
    for r, u in zip(each(runs, "q3.00", 250.0), each(runs, "unbreakable", 250.0)):
        r.s["snapshots"][2]["mean_normal_force_originals_N"] = 3 * u.s["snapshots"][2]["mean_normal_force_originals_N"]


def m_c14(runs):
    for s in (150.0, 200.0):
        for r in each(runs, "q5.50", s):
            r.s["crush_spatial"]["either"] = 0.2     # below the uniform 27 %


MUTATIONS = [
    ("C1", "grows with displacement", m_c1_displacement), ("C1", "grows with axial stress", m_c1_stress),
    ("C2", "falls as q0 rises", m_c2), ("C3", "more than 90 % uncrushed", m_c3),
    ("C4", "almost all crushed", m_c4_almost_all), ("C4", "about 20 % crushed twice", m_c4_twice),
    ("C4", "more secondary crushing at higher stress", m_c4_more),
    ("C5", "coincide early", m_c5_early), ("C5", "weaker separate earlier", m_c5_order),
    ("C5", "separate where crushing starts", m_c5_where),
    ("C6", "peak falls with q0", m_c6), ("C7", "onset close to peak", m_c7),
    ("C8", "onset earlier at higher stress", m_c8_onset), ("C8", "overlap shorter at higher stress", m_c8_overlap),
    ("C9", "unbreakable linear", m_c9_linear), ("C9", "breakable bends down", m_c9_down),
    ("C9", "more nonlinear for smaller q0", m_c9_order),
    ("C10", "all contract", m_c10_contract), ("C10", "more for smaller q0", m_c10_q0),
    ("C10", "more for larger stress", m_c10_stress),
    ("C11", "similar at the strongest", m_c11_similar), ("C11", "about 7.2 mm at the strongest", m_c11_paper),
    ("C11", "spread at the weakest", m_c11_spread),
    ("C12", "anisotropy falls during shear", m_c12_falls), ("C12", "identical at 0 %", m_c12_identical),
    ("C12", "lower with more crushing", m_c12_crushing),
    ("C13", "forces between originals larger for stronger particles", m_c13),
    ("C14", "mainly along diagonals and shear plane", m_c14),
    ("C14", "enriched over uniform spreading (context)", m_c14),
]
# Five seeds with seed scatter (synthetic_runs.NOISE): a failure must be shown against the
# scatter and survive Holm over its claim's comparisons.
SEEDS5 = (1, 2, 3, 4, 5)


def noisy_world(seeds=SEEDS5, scale=0.25, rng_seed=1, mutate=None, mutated_seeds=None):
    runs = world(seeds=seeds)
    if mutate is not None:
        mutate([r for r in runs if mutated_seeds is None or r.seed in mutated_seeds])
    return synth.noise(runs, np.random.default_rng(rng_seed), scale=scale)


@pytest.mark.parametrize("cid,part,mutate", MUTATIONS, ids=[f"{c}-{p}" for c, p, _ in MUTATIONS])
def test_mutation_fails_its_part(cid, part, mutate):
    e = verdicts(noisy_world(mutate=mutate))[cid]
    assert parts_of(e)[part] == "fail", [p["detail"] for p in e["parts"] if p["name"] == part]
    assert e["verdict"] == "fail"
    assert e["seeds_agree"][0] == 0


@pytest.mark.parametrize("cid,part,mutate", MUTATIONS, ids=[f"{c}-{p}" for c, p, _ in MUTATIONS])
def test_the_mutation_on_half_of_the_seeds_is_not_a_pass(cid, part, mutate):
    """Mutated on seeds 1-2 of 4: the seeds disagree, so the part resting on the mutated
    values neither passes nor, where the unmutated half holds it up, fails: the ensemble
    has no evidence either way (trend parts may still pass: their other cells hold them)."""
    e = verdicts(noisy_world(seeds=(1, 2, 3, 4), mutate=mutate, mutated_seeds={1, 2}))[cid]
    assert e["seeds_agree"][0] <= 2
    if part not in TRENDS:
        assert parts_of(e)[part] == "inconclusive", [p["detail"] for p in e["parts"] if p["name"] == part]


def test_every_part_of_every_claim_has_a_failing_mutation():
    have = {(c, p) for c, p, _ in MUTATIONS}
    for cid, e in verdicts(world()).items():
        for p in e["parts"]:
            assert (cid, p["name"]) in have, (cid, p["name"])


def test_seeds_agree_counts_every_step_and_the_trends_apart():
    """One seed reversing one adjacent step of C6 (q4.50 and q5.00 swapped at 200 kPa) while
    its trend over the groups holds: it disagrees "in every step" but agrees on the trends; the
    ensemble's reversal check, which that one seed does not fail, leaves C6 passing. When every
    seed reverses the step, the reversal check fails and no seed agrees on either count."""
    runs = world()
    a = next(r for r in each(runs, "q4.50", 200.0) if r.seed == 2)
    b = next(r for r in each(runs, "q5.00", 200.0) if r.seed == 2)
    a.s["peak"]["ratio"], b.s["peak"]["ratio"] = b.s["peak"]["ratio"], a.s["peak"]["ratio"]
    e = verdicts(runs)["C6"]
    assert e["verdict"] == "pass"
    assert e["seeds_agree"] == [2, 3] and e["seeds_agree_trends"] == [3, 3]
    assert e["agree_label"] == "2/3 (every step), 3/3 (trends)"
    md = claims.render_md(check(runs, CFG), "synthetic", "abc")
    assert "| 2/3 (every step), 3/3 (trends) |" in md
    runs = world()
    m_c2(runs)                       # q5.50 crushes twice q4.50's count at 200 kPa, every seed
    e = verdicts(runs)["C2"]
    assert e["verdict"] == "fail" and e["seeds_agree"] == e["seeds_agree_trends"] == [0, 3]
    assert e["agree_label"] == "0/3"


# Trend parts: one reversed seed of three leaves the ensemble trend standing (it may pass, with
# the disagreement shown); every other part rests on that one value and must not pass.
TRENDS = {"grows with axial stress", "falls as q0 rises", "weaker separate earlier", "peak falls with q0",
          "onset earlier at higher stress", "overlap shorter at higher stress", "more nonlinear for smaller q0",
          "more for smaller q0", "more for larger stress", "lower with more crushing",
          "forces between originals larger for stronger particles"}


@pytest.mark.parametrize("cid,part,mutate", MUTATIONS, ids=[f"{c}-{p}" for c, p, _ in MUTATIONS])
def test_one_seed_of_three_mutated(cid, part, mutate):
    """A mutation in one seed only: the page says that seed disagrees, and a part resting on
    the mutated value is not passed as if every seed agreed."""
    runs = world()
    mutate([r for r in runs if r.seed == 2])
    e = verdicts(runs)[cid]
    assert e["seeds_agree"] == [2, 3]
    if part not in TRENDS:
        assert parts_of(e)[part] in ("inconclusive", "fail")


# ------------------------------------------------------------------------ thresholds
def _set_all(runs, group, sigma, key, value):
    for r in each(runs, group, sigma):
        r.s["crushing"][key] = value


@pytest.mark.parametrize("uncrushed,want", [(0.905, "pass"), (0.90, "inconclusive"), (0.895, "fail")])
def test_c3_at_its_threshold(uncrushed, want):
    runs = world()
    _set_all(runs, "q5.00", 300.0, "crushed_fraction", 1 - uncrushed)
    assert parts_of(verdicts(runs)["C3"])["more than 90 % uncrushed"] == want


@pytest.mark.parametrize("twice,want", [(0.101, "pass"), (0.10, "inconclusive"), (0.099, "fail"),
                                        (0.299, "pass"), (0.301, "fail")])
def test_c4_twice_at_the_band_edges(twice, want):
    runs = world()
    _set_all(runs, "q3.00", 250.0, "crushed_twice_fraction", twice)
    _set_all(runs, "q3.00", 300.0, "crushed_twice_fraction", 0.35)
    assert parts_of(verdicts(runs)["C4"])["about 20 % crushed twice"] == want


@pytest.mark.parametrize("gap_mm,want", [(1.76 - 0.15, "pass"), (1.76 - 0.05, "inconclusive"), (1.76 + 0.15, "fail")])
def test_c7_at_close_fraction_with_the_resolution_margin(gap_mm, want):
    runs = world()
    for r in runs:
        if r.breakable:
            r.s["peak"]["displacement_m"] = r.onset - 0.1e-3   # every other run 0.1 mm off
    for r in each(runs, "q4.50", 250.0):
        r.s["peak"]["displacement_m"] = r.onset + gap_mm * 1e-3
    assert parts_of(verdicts(runs)["C7"])["onset close to peak"] == want


@pytest.mark.parametrize("a1,want", [(0.3 - 0.021, "pass"), (0.3 - 0.019, "inconclusive"), (0.3 + 0.021, "fail")])
def test_c12_drop_at_the_anisotropy_resolution(a1, want):
    runs = world()
    for r in each(runs, "q3.75", 200.0):
        r.s["snapshots"][2]["anisotropy"]["normal"]["xz"]["a"] = a1
    assert parts_of(verdicts(runs)["C12"])["anisotropy falls during shear"] == want


def test_c12_skips_near_isotropic_roses():
    runs = world()
    for r in each(runs, "q3.75", 200.0):
        r.s["snapshots"][0]["anisotropy"]["normal"]["xz"]["a"] = 0.01     # below the 0.02 resolution
        r.s["snapshots"][2]["anisotropy"]["normal"]["xz"]["a"] = 0.015    # "rises": a coin flip
    e = verdicts(runs)["C12"]
    assert parts_of(e)["anisotropy falls during shear"] == "pass"
    assert any("q3.75 200 kPa normal xz" in s for s in e["numbers"]["skipped_near_isotropic"])


def _bend(runs, group, seed, curv):
    """Adds a parabola c·(σ − σ̄)² to one seed's peaks of a group so that its relative
    curvature (envelope.curvature) becomes curv."""
    from analysis.claims.envelope import curvature
    rs = [find(runs, group, s, seed) for s in synth.SIGMAS]
    k0, m = curvature(rs), np.mean([r.s["peak"]["tau_Pa"] for r in rs])
    s = np.array(synth.SIGMAS) * 1e3
    # adding c·(s − s̄)² adds c to the quadratic coefficient and c·v to the mean peak
    v, R2 = np.mean((s - s.mean()) ** 2), (s.max() - s.min()) ** 2
    c = m * (curv - k0) / (R2 - curv * v)
    for r, x in zip(rs, s):
        r.s["peak"]["tau_Pa"] += c * (x - s.mean()) ** 2
    assert curvature(rs) == pytest.approx(curv, abs=1e-9)


@pytest.mark.parametrize("curv,want", [((0.019,) * 3, "pass"), ((0.021,) * 3, "fail"),
                                       ((0.01, 0.02, 0.03), "inconclusive"), ((-0.019,) * 3, "pass")])
def test_c9_unbreakable_linearity_band(curv, want):
    runs = world()
    for seed, k in zip((1, 2, 3), curv):
        _bend(runs, "unbreakable", seed, k)
    assert parts_of(verdicts(runs)["C9"])["unbreakable linear"] == want


# ------------------------------------------------------------------- inconclusive cases
def test_a_single_seed_is_inconclusive_everywhere_it_compares():
    v = verdicts(world(seeds=(1,)))
    assert {e["verdict"] for e in v.values()} <= {"inconclusive", "pass"}
    assert v["C6"]["verdict"] == "inconclusive" and v["C6"]["seeds_agree"] == [1, 1]
    # C14 carries its own sampling error (binomial over the events): evaluable on one seed
    assert v["C14"]["verdict"] == "pass"


def test_a_fallback_scatter_from_config_makes_one_seed_decide():
    cfg = copy.deepcopy(CFG)
    cfg["ensemble"]["fallback_sd"] = {"peak ratio/trend": 0.01, "peak ratio/pair": 0.01}
    assert verdicts(world(seeds=(1,)), cfg)["C6"]["verdict"] == "pass"


def test_a_small_effect_under_large_scatter_is_inconclusive():
    rng = np.random.default_rng(7)
    runs = synth.noise(world(seeds=(1, 2, 3)), rng, scale=1.0)
    # q5.00 and q5.50 peaks 0.005 apart under 0.01 of scatter: cannot be ordered
    for r in runs:
        if r.group == "q5.50":
            r.s["peak"]["ratio"] = find(runs, "q5.00", r.sigma_kPa, r.seed).s["peak"]["ratio"] + 0.005 \
                + rng.normal(0, 0.01)
    e = verdicts(runs)["C6"]
    comps = [c for p in e["parts"] for c in p["comparisons"] if "q5.00 → q5.50" in c["label"]]
    assert comps and all(c["verdict"] == "inconclusive" for c in comps)


# ------------------------------------------------------------- the statistics themselves
def test_false_pass_rate_of_one_comparison_is_alpha():
    """The algebra alone: a null statistic at its margin with unit scatter on 3 seeds, its
    own scatter and 2 degrees of freedom; over 4000 draws the pass rate is α = 2.5 % ± 0.75 %."""
    rng = np.random.default_rng(5)
    passes = 0
    for _ in range(4000):
        c = Comparison("c", "q", {s: float(rng.normal()) for s in (1, 2, 3)})
        judge([c], CFG)
        passes += c.verdict == "pass"
    assert 0.0175 <= passes / 4000 <= 0.0325


def _spread(mean: float, sd: float, n: int = 3) -> dict[int, float]:
    """n seed values with exactly this mean and sample sd."""
    z = np.linspace(-1.0, 1.0, n)
    z = z / np.std(z, ddof=1)
    return {i + 1: float(mean + sd * x) for i, x in enumerate(z)}


def _tcrit(alpha, dof):
    from scipy import stats
    return float(stats.t.ppf(1 - alpha, dof))


@pytest.mark.parametrize("side", ["pass", "fail"])
@pytest.mark.parametrize("beyond", [True, False])
def test_c3_near_its_threshold_under_seed_scatter(side, beyond):
    """C3 at q5.00, 300 kPa with scatter sd = 0.01 on 3 seeds, just beyond or just short of
    the critical value: the pass side at t(α, 2), the fail side at Holm's first level
    t(α/8, 2) over C3's 8 comparisons (every other one far on the pass side)."""
    sd, n, k = 0.01, 3, 8
    se = sd / math.sqrt(n)
    t = _tcrit(0.025, 2) if side == "pass" else _tcrit(0.025 / k, 2)
    d = (1.02 if beyond else 0.98) * t * se * (1 if side == "pass" else -1)
    runs = world()
    for seed, x in _spread(0.9 + d, sd).items():
        find(runs, "q5.00", 300.0, seed).s["crushing"]["crushed_fraction"] = 1 - x
    got = parts_of(verdicts(runs)["C3"])["more than 90 % uncrushed"]
    assert got == (side if beyond else "inconclusive")


def test_holm_decides_which_fail_in_a_family():
    """Four p-values just below α among 75 (C12's case): one comparison's p below α/75 fails,
    the three others, which one-at-a-time α would have failed, are inconclusive."""
    from analysis.claims.verdict import holm
    ps = [1e-5, 0.02, 0.02, 0.024] + [0.9] * 71
    rej, lev = holm(ps, 0.025)
    assert rej == [True] + [False] * 74 and lev[0] == pytest.approx(0.025 / 75)
    assert holm([0.01, 0.012], 0.025)[0] == [True, True]    # 0.01 ≤ α/2, then 0.012 ≤ α/1


def test_a_claim_is_one_family_across_its_parts():
    """A comparison at p_fail ≈ 0.004 fails alone, but not among 20 comparisons of one claim."""
    from analysis.claims.verdict import verdict_of
    bad = Comparison("bad", "q", _spread(-1.0, 0.12))
    assert Part("alone", [bad]).finish(CFG, "").verdict == "fail"
    bad = Comparison("bad", "q", _spread(-1.0, 0.12))
    others = [Comparison(f"ok{i}", "q", _spread(5.0, 0.1)) for i in range(19)]
    v = verdict_of("X", [Part("a", [bad]).finish(CFG, ""), Part("b", others).finish(CFG, "")], {}, "")
    assert 0.025 / 20 < bad.p_fail < 0.025 and v.verdict == "inconclusive" and v.family == 20


def test_each_comparison_has_its_own_scatter():
    """A wide comparison beside narrow ones keeps its own se and degrees of freedom."""
    wide = Comparison("wide", "q", _spread(1.0, 5.0))
    narrow = [Comparison(f"n{i}", "q", _spread(1.0, 0.1)) for i in range(5)]
    judge([wide] + narrow, CFG)
    assert wide.se == pytest.approx(5.0 / math.sqrt(3)) and wide.dof == 2 and wide.verdict == "inconclusive"
    assert all(c.se == pytest.approx(0.1 / math.sqrt(3)) and c.verdict == "pass" for c in narrow)


def test_identical_seeds_are_exact_and_censored_ones_take_the_sign_test():
    """Three seeds at −0.88 mm: measured (two groups from one specimen) they fail exactly;
    censored (a separation at the first output row, so the true value lies at or below) the
    sign test cannot reach α with 3 seeds (p = 1/8), and the power names the seeds needed."""
    exact = Comparison("exact", "q", {1: -0.88, 2: -0.88, 3: -0.88}, margin=0.1)
    judge([exact], CFG)
    assert exact.method == "exact" and exact.verdict == "fail"
    cens = Comparison("cens", "q", {1: -0.88, 2: -0.88, 3: -0.88}, margin=0.1, censored={1: -1, 2: -1, 3: -1})
    p = Part("p", [cens]).finish(CFG, "")
    assert cens.method == "sign test" and cens.p_fail == pytest.approx(1 / 8) and p.verdict == "inconclusive"
    assert p.power["fail_seeds"] == 6 and "fail needs 6 seeds" in p.detail      # 2^-6 < 0.025 < 2^-5
    # a bound pointing across the margin says nothing about the side: no evidence either way
    up = Comparison("up", "q", {1: -0.88, 2: -0.5, 3: -0.7}, margin=0.1, censored={1: 1})
    judge([up], CFG)
    assert up.p_fail == pytest.approx(0.5) and up.verdict == "inconclusive"


def test_bounds_that_support_one_side_keep_the_t_test_for_that_side():
    """Onsets after the end (true ≥ recorded) that still show the statement: the recorded
    values are lower bounds, so their t-test passes it; the fail side uses the sign test."""
    c = Comparison("c", "q", {1: 2.0, 2: 2.4, 3: 2.2}, margin=0.1, censored={2: 1})
    judge([c], CFG)
    assert c.method == "bounded t-test" and c.verdict == "pass" and c.p_fail == 1.0


def _apart_from_the_start(runs):
    for r in each(runs, "q3.00", 200.0):
        r.s["curves"]["shear_stress_Pa"] = (np.asarray(r.s["curves"]["shear_stress_Pa"]) + 0.2 * 200e3).tolist()


def test_censored_separations_reach_the_checker():
    """Every seed's q3.00 curve at 200 kPa differs from the unbreakable one from the first
    row: C5's "coincide early" comparison is a sign test there (the true separation lies at
    or before the start), not a t-test on identical values; 3 unanimous seeds cannot reach
    α, 12 can (2^-12 < α/60, Holm over C5's 60 comparisons)."""
    e = verdicts(_m(_apart_from_the_start, (1, 2, 3)))["C5"]
    c = next(c for p in e["parts"] for c in p["comparisons"] if c["label"].startswith("q3.00 200 kPa: separation"))
    assert c["method"] == "sign test" and c["censored"] == {1: -1, 2: -1, 3: -1}
    assert parts_of(e)["coincide early"] == "inconclusive"
    e = verdicts(_m(_apart_from_the_start, tuple(range(1, 13))))["C5"]
    assert parts_of(e)["coincide early"] == "fail"


def _m(mutate, seeds):
    runs = world(seeds=seeds)
    mutate(runs)
    return runs


def test_power_of_an_inconclusive_part():
    """Mean 0.3, sd 0.5 on 3 seeds: the smallest n with 0.3·√n/0.5 > t(α, n − 1) is 14."""
    c = Comparison("c", "q", _spread(0.3, 0.5))
    p = Part("p", [c]).finish(CFG, "")
    want = next(n for n in range(2, 100) if 0.3 * math.sqrt(n) / 0.5 > _tcrit(0.025, n - 1))
    assert p.verdict == "inconclusive" and p.power["pass_seeds"] == want == 14
    assert p.power["fail_seeds"] is None and "not affordable" in p.detail


def test_point_estimates_against_the_paper_are_printed():
    c = Comparison("bends up", "q", _spread(-0.067, 0.25))
    p = Part("p", [c]).finish(CFG, "")
    assert p.verdict == "inconclusive" and "point estimates against the paper: bends up -0.067" in p.detail


# ------------------------------------------------------------------------ seed mixing
def test_seed_mixing_the_old_construction_got_wrong():
    """Seed 2's specimen is weaker by 0.3 in peak τ/σ for EVERY group: within each seed the
    peak rises with q0 (C6 holds). The old checker swapped seed-2 runs (here: unbreakable)
    into the main seed's set, comparing seed-2 unbreakable with seed-1 breakable groups, and
    failed C6; pairing within a seed passes it."""
    runs = world(seeds=(1, 2))
    for r in runs:
        if r.seed == 2:
            r.s["peak"]["ratio"] -= 0.3
    assert verdicts(runs)["C6"]["verdict"] == "pass"
    # what the old variant "seed 2" was: seed 1's breakable runs with seed 2's unbreakable one
    mixed = [r for r in runs if r.seed == 1 and r.group != "unbreakable"] + \
            [_reseed(r, 1) for r in runs if r.seed == 2 and r.group == "unbreakable"]
    assert parts_of(verdicts(mixed)["C6"])["peak falls with q0"] != "pass"


def _reseed(r, seed):
    x = copy.deepcopy(r)
    x.seed = seed
    return x


def test_rank_trend_on_the_cells_a_seed_has():
    from analysis.claims.ensemble import rank_trend
    line = {i: 2.0 + 0.5 * i for i in range(6)}
    assert rank_trend(line, 6) == pytest.approx(2.5)                       # 0.5 per rank × 5
    assert rank_trend({i: line[i] for i in (0, 3, 4, 5)}, 6) == pytest.approx(2.5)
    assert rank_trend({i: line[i] for i in (1, 2, 3, 4, 5)}, 6) is None     # lacks the first cell
    assert rank_trend({i: line[i] for i in (0, 5)}, 6) is None              # two ends only
    assert rank_trend({0: 1.0, 1: 3.0}, 2) == pytest.approx(2.0)


def test_groups_on_fewer_seeds_keep_the_third_seed_in_the_trends():
    """main.seeds_by_group: q3.75 and q4.50 without seed 3. Seed 3 still measures every
    trend over the groups (on four of six), the pair checks touching those groups use seeds
    1-2, and the passing world still passes."""
    runs = [r for r in world() if not (r.group in ("q3.75", "q4.50") and r.seed == 3)]
    v = verdicts(runs)
    assert {k: e["verdict"] for k, e in v.items()} == {k: "pass" for k in IDS}
    comps = [c for p in v["C6"]["parts"] for c in p["comparisons"]]
    for c in comps:
        seeds = sorted(int(k) for k in c["values"])
        touches = any(g in c["label"] for g in ("q3.75", "q4.50"))
        assert seeds == ([1, 2] if touches and "→" in c["label"] else [1, 2, 3]), c["label"]
    c9 = next(c for p in v["C9"]["parts"] for c in p["comparisons"] if c["label"].startswith("trend of curvature"))
    assert sorted(int(k) for k in c9["values"]) == [1, 2, 3]


def test_seed_runs_of_a_subset_are_paired_only_where_their_seed_has_both():
    runs = world(seeds=(1,))
    extra = [_reseed(r, 2) for r in runs if r.group in ("unbreakable", "q3.00") and r.sigma_kPa == 150.0]
    for r in extra:
        r.kind, r.name = "seed", f"seed2_{r.group}_s150"
    e = verdicts(runs + extra)["C6"]
    trend150 = next(c for p in e["parts"] for c in p["comparisons"] if c["label"].startswith("150 kPa: trend"))
    assert list(trend150["values"]) == ["1"] or list(trend150["values"]) == [1]   # seed 2 lacks the middle groups
    pair = next(c for p in e["parts"] for c in p["comparisons"] if c["label"] == "150 kPa: q5.50 → unbreakable")
    assert sorted(pair["values"]) == [1]


# -------------------------------------------------------------------------- gating
def _gate(runs, group, sigma, **over):
    for r in each(runs, group, sigma):
        for k, v in over.items():
            r.s[k] = v


@pytest.mark.parametrize("over,why", [
    ({"inertial_number": {"median": 1e-2}}, "inertial number"),
    ({"servo": {"mean_abs_deviation": 0.505}}, "servo"),
    ({"servo": None}, "missing record: servo"),
])
def test_a_gated_run_cannot_pass(over, why):
    runs = world()
    _gate(runs, "q5.50", 250.0, **over)
    rep = check(runs, CFG)
    gated = rep["run_checks"]["gated"]
    assert {r.name for r in each(runs, "q5.50", 250.0)} == set(gated) and all(why in w for w in gated.values())
    v = {e["id"]: e for e in rep["claims"]}
    assert v["C3"]["verdict"] == "not evaluable" and v["C3"]["label"] == "not evaluable: run checks"
    assert "without the gate: pass" in v["C3"]["reason"]
    assert v["C1"]["verdict"] == "not evaluable"        # C1 reads every breakable run
    md = claims.render_md(rep, "synthetic", "abc")
    assert "not evaluable: run checks" in md and "Run checks:" in md


def test_the_damping_share_gates_unbreakable_runs_only():
    lim = CFG["run_checks"]["unbreakable_damping_work_fraction_max_by_local_damping"][0.3]
    runs = world()
    _gate(runs, "unbreakable", 250.0, engine_balances={"damping_work_fraction": 2 * lim})
    _gate(runs, "q5.50", 250.0, engine_balances={"damping_work_fraction": 2 * lim})
    rep = check(runs, CFG)
    gated = rep["run_checks"]["gated"]
    assert set(gated) == {r.name for r in each(runs, "unbreakable", 250.0)}    # not the breakable ones
    assert all("damping" in w for w in gated.values())
    v = {e["id"]: e for e in rep["claims"]}
    assert v["C3"]["verdict"] == "pass"        # C3 reads only breakable runs at q0 > 4.5 MPa
    runs = world()
    _gate(runs, "unbreakable", 250.0, engine_balances={"damping_work_fraction": lim})  # at the bound
    assert check(runs, CFG)["run_checks"]["gated"] == {}


def test_the_damping_bound_is_the_one_measured_at_the_runs_alpha():
    bounds = CFG["run_checks"]["unbreakable_damping_work_fraction_max_by_local_damping"]
    share = (bounds[0.1] + bounds[0.3]) / 2        # harmless at alpha 0.3, a drag at 0.1
    runs = world()
    _gate(runs, "unbreakable", 250.0, engine_balances={"damping_work_fraction": share})
    assert check(runs, CFG)["run_checks"]["gated"] == {}
    _gate(runs, "unbreakable", 250.0, local_damping=0.1)
    gated = check(runs, CFG)["run_checks"]["gated"]
    assert set(gated) == {r.name for r in each(runs, "unbreakable", 250.0)}
    assert all("local damping 0.1" in w for w in gated.values())
    # an alpha without a measured bound (0.7: its rate test failed) and one not recorded are gated
    for alpha, why in ((0.7, "no bound measured at local damping 0.7"), (None, "(not recorded)")):
        runs = world()
        _gate(runs, "unbreakable", 150.0, local_damping=alpha)
        gated = check(runs, CFG)["run_checks"]["gated"]
        assert set(gated) == {r.name for r in each(runs, "unbreakable", 150.0)}
        assert all(why in w for w in gated.values())
    # manifests carry the config as JSON, whose keys are strings
    cfg = {**CFG, "run_checks": {**CFG["run_checks"], "unbreakable_damping_work_fraction_max_by_local_damping":
                                 {str(a): v for a, v in bounds.items()}}}
    runs = world()
    _gate(runs, "unbreakable", 250.0, engine_balances={"damping_work_fraction": 2 * bounds[0.3]})
    assert set(check(runs, cfg)["run_checks"]["gated"]) == {r.name for r in each(runs, "unbreakable", 250.0)}


def test_first_step_crushes_gate_only_the_onset_and_a_failure_stays_a_failure():
    from analysis.claims.ensemble import uses_onset
    runs = world()
    for r in each(runs, "q3.00", 300.0):
        r.s["crushing"]["first_step_events"] = 200     # 5.6 % of the originals
    m_c3(runs)                                         # C3 fails on runs that pass the checks
    rep = check(runs, CFG)
    assert set(rep["run_checks"]["gated"]) == {r.name for r in each(runs, "q3.00", 300.0)}
    assert all("first-step crushes" in w for w in rep["run_checks"]["gated"].values())
    v = {e["id"]: e for e in rep["claims"]}
    assert v["C3"]["verdict"] == "fail"
    # the crushed counts are the protocol's (one consolidated specimen): C2 stays judged...
    assert v["C2"]["verdict"] == verdicts(world())["C2"]["verdict"] == "pass" and not v["C2"]["gates"]
    # ...while every comparison reading the onset of those runs is gated, and nothing else is
    for e in rep["claims"]:
        for p in e["parts"]:
            for c in p["comparisons"]:
                reads_onset = uses_onset(c["quantity"])
                touches = any(n.startswith("q3.00") and "300" in n for n in c["runs"])
                assert bool(c["gated"]) == (reads_onset and touches), (e["id"], c["label"])
    assert v["C7"]["label"] == v["C8"]["label"] == "not evaluable: run checks"
    md = claims.render_md(rep, "synthetic", "abc")
    assert "these gate only the comparisons reading the crushing onset: C5 (separate where crushing starts)" in md


# ----------------------------------------------------------------------- C13 measure
def test_c13_reads_the_originals_force_not_the_diluted_mean():
    runs = world()
    # fragments add weak contacts: the mean over all contacts falls with crushing in every
    # group, while the force between originals still rises with q0
    for r in runs:
        for sn in r.s["snapshots"]:
            sn["mean_normal_force_N"] = 1.0 / (1 + r.s["crushing"]["crushed_fraction"])
    assert verdicts(runs)["C13"]["verdict"] == "pass"


# ---------------------------------------------------------------- not evaluable, report
def test_missing_runs_make_claims_not_evaluable():
    v = verdicts([r for r in world() if r.group == "unbreakable"])
    for cid in ("C1", "C2", "C3", "C4", "C5", "C6", "C7", "C8", "C9", "C11", "C13", "C14"):
        assert v[cid]["verdict"] == "not evaluable", cid
    assert parts_of(v["C10"]) == {"all contract": "pass", "more for smaller q0": "not evaluable",
                                  "more for larger stress": "pass"}


def test_c4_second_crushing_not_evaluable_when_children_cannot_crush():
    runs = world()
    for r in runs:
        r.s["crushing"]["children_can_crush"] = False
    e = verdicts(runs)["C4"]
    assert parts_of(e) == {"almost all crushed": "pass", "about 20 % crushed twice": "not evaluable",
                           "more secondary crushing at higher stress": "not evaluable"}
    m_c4_almost_all(runs)
    assert verdicts(runs)["C4"]["verdict"] == "fail"


def test_c14_too_few_events_not_evaluable():
    runs = world()
    for s in (150.0, 200.0):
        for r in each(runs, "q5.50", s):
            r.s["crush_spatial"]["events"] = 3
    assert verdicts(runs)["C14"]["verdict"] == "not evaluable"


def test_tension_numbers_are_ensemble_means():
    t = next(x for x in check(world(), CFG)["tension"] if x["group"] == "q5.00" and x["sigma_kPa"] == 250.0)
    k = (3.0 / 5.0) ** 3.3
    assert t["k"] == pytest.approx(k) and t["jensen_bound"] == pytest.approx(1 - 0.07 ** k)
    assert t["measured"] == pytest.approx(0.93 * 0.08) and t["below_bound"] and t["seeds"] == 3


def _write_profile(tmp_path, runs, with_claims=True):
    entries = []
    for r in runs:
        p = tmp_path / "summaries" / f"{r.name}.json"
        p.parent.mkdir(exist_ok=True)
        p.write_text(json.dumps(claims.json_safe(r.s)))
        entries.append({"name": r.name, "kind": r.kind, "group": r.group, "q0_MPa": r.q0_MPa,
                        "sigma_kPa": r.sigma_kPa, "seed": r.seed, "result": "x.h5", "summary": str(p)})
    man = {"profile": "synthetic", "commit": "abc", "runs": entries}
    if with_claims:
        man["claims"] = CFG
    mp = tmp_path / "manifest.json"
    mp.write_text(json.dumps(man))
    return mp


def test_cli_writes_one_row_per_claim_with_both_numbers(tmp_path):
    runs = world()
    m_c3(runs)
    mp = _write_profile(tmp_path, runs)
    assert claims.main(["--manifest", str(mp), "--out-dir", str(tmp_path / "out")]) == 0
    rep = json.loads((tmp_path / "out" / "claims.json").read_text())
    assert rep["counts"] == {"pass": 13, "fail": 1, "inconclusive": 0, "not evaluable": 0}
    md = (tmp_path / "out" / "claims.md").read_text()
    rows = [l for l in md.splitlines() if l.startswith("| C")]
    assert len(rows) == 14
    c3 = next(l for l in rows if l.startswith("| C3:"))
    assert "**fail**" in c3 and "> 90 % uncrushed" in c3 and "15.0%" not in c3 and "0/3" in c3
    assert "figures/fig09_size_classes.png" in c3
    assert "Protocol:" in md and "stiffness scale 1" in md and "local damping 0.3," in md and "C3/C4 tension" in md
    assert "crushing zone" not in md  # the zone's damping is the local damping here
    assert not list((tmp_path / "out").glob(".*tmp*"))


def test_cli_falls_back_to_config_file_and_reports_missing_summary(tmp_path, capsys):
    mp = _write_profile(tmp_path, world(groups={"unbreakable": None, "q3.00": 3.0}), with_claims=False)
    man = json.loads(mp.read_text())
    man["runs"].append({"name": "q5.50_s150", "kind": "main", "group": "q5.50", "q0_MPa": 5.5,
                        "sigma_kPa": 150, "seed": 1, "result": "x", "summary": str(tmp_path / "none.json")})
    mp.write_text(json.dumps(man))
    assert claims.main(["--manifest", str(mp), "--out-dir", str(tmp_path / "o")]) == 0
    rep = json.loads((tmp_path / "o" / "claims.json").read_text())
    assert rep["config"]["C3"]["uncrushed_min"] == 0.9 and any("q5.50_s150" in p for p in rep["problems"])
    assert "q5.50_s150" in capsys.readouterr().err


def test_cli_bad_manifest_exit_2(tmp_path, capsys):
    bad = tmp_path / "m.json"
    bad.write_text("{not json")
    assert claims.main(["--manifest", str(bad), "--out-dir", str(tmp_path)]) == 2
    assert str(bad) in capsys.readouterr().err


def test_cli_states_the_rate_verdict_of_the_ensemble_test(tmp_path):
    """claims.md states rate independence as analysis.rate judges it: the profiles' rate runs
    have one seed a side, so "too few seeds", never a pass from a fixed tolerance."""
    runs = world()
    mp = _write_profile(tmp_path, runs)
    man = json.loads(mp.read_text())
    main = next(e for e in man["runs"] if e["group"] == "unbreakable" and e["seed"] == 1)
    for f in (0.5, 1.0):
        man["runs"].append(dict(main, name=f"rate_unbreakable_x{f:g}", kind="rate", velocity_factor=f))
    mp.write_text(json.dumps(man))
    assert claims.main(["--manifest", str(mp), "--out-dir", str(tmp_path / "out")]) == 0
    rep = json.loads((tmp_path / "out" / "claims.json").read_text())
    (cell,) = rep["rate"]
    assert cell["group"] == "unbreakable" and cell["verdict"] == "too few seeds" and cell["seeds"] == [1, 1]
    md = (tmp_path / "out" / "claims.md").read_text()
    assert "**Rate independence**" in md and f"at {main['sigma_kPa']:g} kPa **too few seeds** (1/1 seeds)" in md
    # without rate runs the page says so
    (tmp_path / "b").mkdir()
    assert claims.main(["--manifest", str(_write_profile(tmp_path / "b", runs)), "--out-dir", str(tmp_path / "o2")]) == 0
    assert "no rate runs in this profile" in (tmp_path / "o2" / "claims.md").read_text()


def test_a_profile_without_rate_runs_names_where_its_rate_test_is(tmp_path):
    mp = _write_profile(tmp_path, world())
    man = json.loads(mp.read_text())
    man["rate_evidence"] = "docs/protocol.md, section 5 (study_scatter, five seeds a side)"
    mp.write_text(json.dumps(man))
    assert claims.main(["--manifest", str(mp), "--out-dir", str(tmp_path / "out")]) == 0
    md = (tmp_path / "out" / "claims.md").read_text()
    assert ("no rate runs in this profile; its protocol's rate test: docs/protocol.md, section 5 "
            "(study_scatter, five seeds a side).") in md
    # and a profile that names none says that too, instead of staying silent
    man.pop("rate_evidence")
    mp.write_text(json.dumps(man))
    assert claims.main(["--manifest", str(mp), "--out-dir", str(tmp_path / "o2")]) == 0
    assert "it names no rate test of its protocol" in (tmp_path / "o2" / "claims.md").read_text()


def test_the_protocol_line_states_a_crushing_zone_damped_apart_from_the_bulk():
    from analysis.claims import report
    assert report._zone({"local_damping": [0.0, 0.0], "crush_damping": [0.7, 0.7]}) == " (crushing zone 0.7)"
    assert report._zone({"local_damping": [0.3, 0.3], "crush_damping": [0.3, 0.3]}) == ""
    assert report._zone({"local_damping": [0.3, 0.3]}) == ""
    pr = {"shear_velocity_mm_s": [1000, 1000], "inertial_number_median": [0.01, 0.02], "stiffness_scale": [1, 1],
          "local_damping": [0.0, 0.0], "crush_damping": [0.7, 0.7], "growth_duration_s": [3e-3, 3e-3]}
    text = report.protocol_text(pr, [1, 2])
    assert text == ("shear velocity 1000 mm/s, inertial number (median) 0.01–0.02, stiffness scale 1, "
                    "local damping 0 (crushing zone 0.7), growth 3 ms; seeds 1, 2")
    rep = check(world(seeds=(1, 2)), CFG)
    assert rep["protocol_text"] == report.protocol_text(rep["protocol"], [1, 2])
    assert f"**Protocol:** {rep['protocol_text']}." in claims.render_md(rep, "synthetic", "abc")


def test_a_mean_that_is_rounding_noise_against_its_scatter_prints_as_zero():
    c = Comparison("trend", "q", {1: 0.0, 2: 0.0}, unit="mm")
    c.mean, c.se, c.verdict = -1.844e-29, 1.31, "inconclusive"
    assert c.text().startswith("trend: 0 ± 1.31 mm, n = 2")
    c.mean = 0.25
    assert c.text().startswith("trend: 0.25 ± 1.31 mm")


# ------------------------------------------------- every part from pass to fail, step by step
def _blend(a, b, lam):
    """Summary a moved the fraction lam of the way to summary b, in every number that differs."""
    if isinstance(a, dict):
        return {k: _blend(a[k], b[k], lam) if k in b else a[k] for k in a}
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        return [_blend(x, y, lam) for x, y in zip(a, b)]
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool) and a != b:
        return a + lam * (b - a)
    return a


LAMBDAS = (0.0, 0.15, 0.3, 0.45, 0.6, 0.75, 1.0)
_ORDER = {"pass": 0, "inconclusive": 1, "fail": 2}


@pytest.mark.parametrize("cid,part,mutate", MUTATIONS, ids=[f"{c}-{p}" for c, p, _ in MUTATIONS])
def test_each_part_moves_from_pass_to_fail_without_turning_back(cid, part, mutate):
    """The passing world (five seeds, a tenth of the seed scatter) moved step by step towards the failing
    mutation: the part's verdict goes pass → (inconclusive) → fail and never back, so every
    part has near-threshold worlds on both sides of each of its flips."""
    from analysis.claims.ensemble import Ensemble
    from analysis.claims.registry import CLAIMS
    claim = next(c for c in CLAIMS if c.id == cid)
    base, bad = noisy_world(scale=0.1), noisy_world(scale=0.1, mutate=mutate)
    seq = []
    for lam in LAMBDAS:
        runs = copy.deepcopy(base)
        for r, m in zip(runs, bad):
            r.s = _blend(r.s, m.s, lam)
        seq.append(next(p.verdict for p in claim.evaluate(Ensemble(runs, CFG), CFG).parts if p.name == part))
    assert seq[0] == "pass" and seq[-1] == "fail", seq
    assert all(_ORDER[a] <= _ORDER[b] for a, b in zip(seq, seq[1:])), seq
