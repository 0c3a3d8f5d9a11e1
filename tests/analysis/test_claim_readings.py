"""The readings of C1, C4, C12, C13, C14 (and the order C6 prints), on synthetic ensembles
with seed scatter: every seed's value differs, by an amount that differs between cells, with
the ensemble mean of each cell set exactly (zero-mean offsets), so that each world sits where
the test says relative to its threshold. Worlds meant to fail use five seeds: a failure is
decided by Holm's step-down over every comparison of the claim, which with three seeds (two
degrees of freedom) takes a far larger effect than a pass does."""
from __future__ import annotations

import re

import numpy as np
import pytest

import synthetic_runs as synth
from synthetic_runs import D, U, find_all, world
from analysis.claims import load_config
from analysis.claims.ensemble import Ensemble
from analysis.claims.ordering import ordered_row, relation
from analysis.claims.registry import CLAIMS
from analysis.claims.report import evaluate

CFG = load_config()
SEEDS3, SEEDS5 = (1, 2, 3), (1, 2, 3, 4, 5)
_BASE = {3: (1.0, -0.3, -0.7), 5: (1.0, -0.6, 0.3, -0.9, 0.2)}   # zero mean, unequal steps


def claim(runs, cid, cfg=CFG):
    return evaluate(next(c for c in CLAIMS if c.id == cid), Ensemble(runs, cfg), cfg)


def parts(v):
    return {p.name: p.verdict for p in v.parts}


def scatter(runs, key, sd, rng_seed=0):
    """{run name: offset}: per cell (group, stress) the zero-mean offsets of its seeds, in a
    random order, scaled to sd × a factor in [0.5, 1.5] drawn per cell (unequal scatter)."""
    rng = np.random.default_rng(rng_seed + sum(map(ord, key)))
    out = {}
    for cell in sorted({(r.group, r.sigma_kPa) for r in runs}):
        rs = sorted(find_all(runs, *cell), key=lambda r: r.seed)
        if len(rs) == 1:     # one seed: no scatter to draw
            out[rs[0].name] = 0.0
            continue
        base = np.asarray(_BASE[len(rs)])
        base = base / np.std(base, ddof=1)
        offs = rng.permutation(base) * sd * rng.uniform(0.5, 1.5)
        out.update({r.name: float(o) for r, o in zip(rs, offs)})
    return out


# ------------------------------------------------------------------------------ C1
def set_curve(r, at: dict):
    """The run's cumulative event curve through {fraction of D: fraction of its final count}
    (0 at the start, the final count at the end), piecewise linear."""
    xs = [0.0] + sorted(at) + [1.0]
    ys = [0.0] + [at[x] for x in sorted(at)] + [1.0]
    r.s["curves"]["crush_events_total"] = np.round(r.events * np.interp(U / D, xs, ys)).astype(int).tolist()


def c1_world(seeds, share, sd, cells=None, early=None):
    """Every breakable run of `cells` (default all; the others 50 %) adds `share` (+ scatter
    sd) of its final count in the second half, at an even rate in each half; `early` {cell:
    fraction of the final count at 25 %} (± 5 % of it)."""
    runs = world(seeds=seeds)
    off, off_early = scatter(runs, "share", sd), scatter(runs, "early", 0.05)
    for r in runs:
        if not r.breakable:
            continue
        sh = share if cells is None or (r.group, r.sigma_kPa) in cells else 0.5
        sh = float(np.clip(sh + off[r.name], 0.0, 0.999))
        at = {0.5: 1.0 - sh, 0.75: 1.0 - sh / 2, 0.25: (1.0 - sh) / 2}
        if (r.group, r.sigma_kPa) in (early or {}):
            at[0.25] = min(early[(r.group, r.sigma_kPa)] * (1 + off_early[r.name]), at[0.5])
        set_curve(r, at)
    return runs


def test_c1_passing_world():
    v = claim(c1_world(SEEDS3, 0.4, 0.03), "C1")
    assert parts(v) == {"grows with displacement": "pass", "grows with axial stress": "pass"}
    assert v.verdict == "pass" and "second half 40% of the final crush events" in v.ours


def test_c1_a_count_that_stops_at_half_fails_though_it_is_larger_at_the_end():
    """Every run of q3.75 adds 0-2 % in the second half (stragglers): more at the end than at
    half, which the old reading passed; below the 10 % the paper's "increases" needs."""
    runs = c1_world(SEEDS5, 0.01, 0.004, cells={("q3.75", s) for s in synth.SIGMAS})
    assert all(r.events > np.asarray(r.s["curves"]["crush_events_total"])[len(U) // 2]
               for r in runs if r.group == "q3.75")
    v = claim(runs, "C1")
    assert parts(v)["grows with displacement"] == "fail" and v.verdict == "fail"


def test_c1_second_half_share_near_its_threshold():
    above = c1_world(SEEDS3, 0.13, 0.004, cells={("q4.50", 200.0)})
    assert parts(claim(above, "C1"))["grows with displacement"] == "pass"
    below = c1_world(SEEDS5, 0.07, 0.002, cells={("q4.50", 200.0)})
    assert parts(claim(below, "C1"))["grows with displacement"] == "fail"


def test_c1_second_half_share_at_its_threshold_under_scatter_is_inconclusive():
    runs = c1_world(SEEDS3, 0.10, 0.015, cells={("q4.50", 200.0)})
    assert parts(claim(runs, "C1"))["grows with displacement"] == "inconclusive"


def test_c1_stress_order_is_tested_along_the_shear_not_only_at_the_end():
    """q3.75 at 150 kPa has crushed half its final count by 25 % of D, the higher stresses
    almost nothing: at 25 % the count falls with stress, though the final count rises."""
    early = {("q3.75", 150.0): 0.5, ("q3.75", 200.0): 0.01, ("q3.75", 250.0): 0.01, ("q3.75", 300.0): 0.01}
    runs = c1_world(SEEDS5, 0.4, 0.02, early=early)
    v = claim(runs, "C1")
    assert parts(v) == {"grows with displacement": "pass", "grows with axial stress": "fail"}
    failing = [c.label for p in v.parts for c in p.comparisons if c.verdict == "fail"]
    assert failing and all("q3.75 at 25% of D" in x for x in failing)


def test_c1_stress_order_flat_under_scatter_is_inconclusive():
    """At 25 % q3.75 has the same count per original at every stress, ± scatter."""
    runs = c1_world(SEEDS3, 0.4, 0.02)
    off = scatter(runs, "early", 0.01)
    for r in runs:
        if r.group == "q3.75":
            tot = np.asarray(r.s["curves"]["crush_events_total"], dtype=float)
            at = 0.2 + off[r.name]
            q = len(U) // 4
            tot[:q + 1] = np.round(np.linspace(0, at * r.originals, q + 1))
            tot[q + 1:] = np.maximum(tot[q + 1:], tot[q])
            r.s["curves"]["crush_events_total"] = tot.astype(int).tolist()
    v = claim(runs, "C1")
    assert parts(v)["grows with axial stress"] == "inconclusive"
    trend = next(c for c in v.parts[1].comparisons if c.label.startswith("q3.75 at 25% of D: trend"))
    assert trend.verdict == "inconclusive"


def test_c1_a_group_that_has_not_crushed_yet_is_not_compared():
    runs = c1_world(SEEDS3, 0.4, 0.03, early={("q5.50", s): 0.0 for s in synth.SIGMAS})
    v = claim(runs, "C1")
    assert parts(v)["grows with axial stress"] == "pass"
    assert "q5.50 at 25%" in v.parts[1].detail and v.numbers["not_compared_no_crush_yet"] == ["q5.50 at 25%"]
    assert not any(c.label.startswith("q5.50 at 25%") for c in v.parts[1].comparisons)


# ------------------------------------------------------------------------------ C4
def c4_world(seeds, crushed=None, twice=None, sd=0.01, can_crush=None):
    runs = world(seeds=seeds)
    off = scatter(runs, "c4", sd)
    for r in runs:
        cr = r.s["crushing"]
        if r.group == "q3.00":
            if crushed is not None and r.sigma_kPa == 250.0:
                cr["crushed_fraction"] = crushed
            if twice is not None and r.sigma_kPa == 250.0:
                cr["crushed_twice_fraction"] = twice
            cr["crushed_fraction"] = float(np.clip(cr["crushed_fraction"] + off[r.name], 0, 1))
            cr["crushed_twice_fraction"] = float(max(cr["crushed_twice_fraction"] + off[r.name], 0))
        if can_crush is not None and r.breakable:
            cr["children_can_crush"] = can_crush
    return runs


def test_c4_passing_world_prints_the_twice_fraction():
    v = claim(c4_world(SEEDS3, sd=0.005, can_crush=True), "C4")
    assert v.verdict == "pass" and "twice 20%" in v.ours and "not evaluable" not in v.ours


def test_c4_prints_twice_not_evaluable_where_children_cannot_crush():
    v = claim(c4_world(SEEDS3, twice=0.0, can_crush=False), "C4")
    assert "twice not evaluable (d_lim keeps children from crushing)" in v.ours
    assert "twice 0%" not in v.ours and "%)" not in v.ours.split("twice")[1]
    assert parts(v) == {"almost all crushed": "pass", "about 20 % crushed twice": "not evaluable",
                        "more secondary crushing at higher stress": "not evaluable"}


def test_c4_failing_world():
    v = claim(c4_world(SEEDS5, crushed=0.5, can_crush=False), "C4")
    assert parts(v)["almost all crushed"] == "fail" and v.verdict == "fail"
    assert "crushed 50%" in v.ours and "twice not evaluable" in v.ours


def test_c4_twice_at_the_band_edge_under_scatter_is_inconclusive():
    v = claim(c4_world(SEEDS3, twice=0.10, sd=0.02, can_crush=True), "C4")
    assert parts(v)["about 20 % crushed twice"] == "inconclusive"


# ----------------------------------------------------------------------------- C12
def c12_world(seeds, yz20=None, sd=0.005, xy_rises=False):
    """The synthetic fabric with a y–z rose (the x–z fit, θa 105°: 15° off z the other way);
    at 20 % both vertical roses scatter (sd), yz's a set to yz20[(group, σ)] where given.
    The 0 % fabric is left without scatter: each seed's groups share one specimen."""
    runs = world(seeds=seeds)
    off_yz, off_xz = scatter(runs, "yz", sd), scatter(runs, "xz", 0.7 * sd)
    for r in runs:
        for k, sn in enumerate(r.s["snapshots"]):
            for f in ("normal", "tangential"):
                an = sn["anisotropy"][f]
                an["yz"] = dict(an["xz"], theta_a_deg=105.0)
                if k == 2:
                    an["yz"]["a"] = (yz20 or {}).get((r.group, r.sigma_kPa), an["xz"]["a"]) + off_yz[r.name]
                    an["xz"]["a"] += off_xz[r.name]
                    if xy_rises:
                        an["xy"]["a"] += 0.3
    return runs


def test_c12_passing_world_reads_both_vertical_sections():
    v = claim(c12_world(SEEDS3), "C12")
    assert v.verdict == "pass", [(p.name, p.verdict, p.detail[:200]) for p in v.parts]
    labels = [c.label for p in v.parts for c in p.comparisons]
    assert any(" yz" in x for x in labels) and any(" xz" in x for x in labels)
    assert not any(" xy" in x for x in labels)
    assert v.numbers["roses_not_measured"] == [] and "not measured" not in v.ours


def test_c12_the_horizontal_rose_is_not_read():
    """x–y anisotropy that rises during the shear: no claim of Figs. 13–14 speaks of it."""
    assert claim(c12_world(SEEDS3, xy_rises=True), "C12").verdict == "pass"


def test_c12_a_yz_rose_that_does_not_fall_fails():
    v = claim(c12_world(SEEDS5, yz20={("q3.75", s): 0.4 for s in synth.SIGMAS}), "C12")
    assert parts(v)["anisotropy falls during shear"] == "fail" and v.verdict == "fail"
    bad = [c.label for c in v.parts[0].comparisons if c.verdict == "fail"]
    assert bad and all("q3.75" in x and " yz" in x for x in bad)


@pytest.mark.parametrize("a20,seeds,sd,want", [
    (0.27, SEEDS3, 0.001, "pass"),           # falls by 0.03: 0.01 beyond the 0.02 margin
    (0.33, SEEDS5, 0.001, "fail"),           # rises by 0.03: 0.01 beyond the margin
    (0.28, SEEDS3, 0.01, "inconclusive"),    # falls by the margin, under scatter
])
def test_c12_yz_drop_near_the_resolution(a20, seeds, sd, want):
    v = claim(c12_world(seeds, yz20={("q3.75", 200.0): a20}, sd=sd), "C12")     # a(0 %) = 0.3
    assert parts(v)["anisotropy falls during shear"] == want


def test_c12_on_summaries_without_the_yz_rose():
    """Summaries made before the y–z rose: the x–z roses decide, the y–z ones are reported as
    not measured; with no configured rose in the summaries the claim is not evaluable."""
    runs = world(seeds=SEEDS3)
    off = scatter(runs, "xz", 0.005)
    for r in runs:
        r.s["snapshots"][2]["anisotropy"]["normal"]["xz"]["a"] += off[r.name]
    v = claim(runs, "C12")
    assert v.verdict == "pass" and v.numbers["roses_not_measured"] == ["normal yz", "tangential yz"]
    assert "normal yz, tangential yz not measured" in v.ours
    assert all("not measured" in p.detail for p in v.parts)
    cfg = dict(CFG, C12=dict(CFG["C12"], roses=[["normal", "yz"]]))
    assert claim(runs, "C12", cfg).verdict == "not evaluable"


def test_c12_reports_the_0_percent_direction_against_z_as_context():
    v = claim(c12_world(SEEDS3), "C12")
    assert "θa(0 %) 15° from z (paper ±15°, context)" in v.ours     # 75° and 105°: both 15° off z
    assert v.numbers["theta_a_from_z_0_deg_mean"]["normal_yz"] == pytest.approx(15.0)
    assert len(v.parts) == 3                                          # not a part


# ----------------------------------------------------------------------------- C13
def c13_world(seeds, sd=0.02, force=None):
    """Force between originals per snapshot, × force(run) where given, with scatter."""
    runs = world(seeds=seeds)
    off = scatter(runs, "c13", sd)
    for r in runs:
        for sn in r.s["snapshots"][1:]:
            f = sn["mean_normal_force_originals_N"] * (force(r) if force else 1.0)
            sn["mean_normal_force_originals_N"] = f * (1 + off[r.name])
    return runs


def test_c13_passing_world_prints_rising_order():
    v = claim(c13_world(SEEDS3), "C13")
    assert v.verdict == "pass"
    row = v.ours.split(": ", 1)[1]
    assert row.count(" < ") == 5 and ">" not in row


def test_c13_failing_world_prints_the_falling_order():
    """q5.50 below q5.00 by 30 % at every stress and snapshot: the trend still rises over six
    groups, the q5.00 → q5.50 reversal check fails, and the headline shows q5.00 > q5.50."""
    v = claim(c13_world(SEEDS5, sd=0.01, force=lambda r: 0.7 if r.group == "q5.50" else 1.0), "C13")
    assert v.verdict == "fail"
    assert [c.label for c in v.parts[0].comparisons if c.verdict == "fail"]
    assert all("q5.00 → q5.50" in c.label for c in v.parts[0].comparisons if c.verdict == "fail")
    assert re.search(r"q5\.00 \S+ > q5\.50 \S+ < unbreakable", v.ours), v.ours


def test_c13_flat_forces_under_scatter_are_inconclusive():
    flat = lambda r: 1.0 / synth.summary(r.group, r.sigma_kPa)["snapshots"][2]["mean_normal_force_originals_N"] * 4.0
    v = claim(c13_world(SEEDS3, sd=0.05, force=flat), "C13")
    assert v.verdict == "inconclusive"


def test_ordering_prints_the_relation_of_the_means():
    assert relation(1.0, 2.0, "{:.3g}") == "<" and relation(2.0, 1.0, "{:.3g}") == ">"
    assert relation(1.0, 1.0, "{:.3g}") == "=" and relation(1.0, 1.0001, "{:.3g}") == "≈"
    assert relation(None, 1.0, "{:.3g}") == ","
    assert ordered_row({"a": 0.0346, "b": 0.034, "c": 0.0433}) == "a 0.0346 > b 0.034 < c 0.0433"
    assert ordered_row({"a": 1.0, "b": None, "c": 2.0}) == "a 1, b –, c 2"


def test_c6_prints_the_order_of_its_means():
    runs = world(seeds=SEEDS3)
    off = scatter(runs, "c6", 0.005)
    for r in runs:
        r.s["peak"]["ratio"] += off[r.name]
    assert ">" not in claim(runs, "C6").ours
    for r in runs:
        if r.group == "q5.50" and r.sigma_kPa == 300.0:
            r.s["peak"]["ratio"] = find_all(runs, "q5.00", 300.0)[0].s["peak"]["ratio"] - 0.05
    v = claim(runs, "C6")
    assert "q5.00" in v.ours and " > q5.50 " in v.ours and v.ours.count(" < ") == 4


# ----------------------------------------------------------------------------- C14
def c14_world(seeds, either, sd, uniform=0.27):
    runs = world(seeds=seeds)
    off = scatter(runs, "c14", sd)
    for r in runs:
        cs = r.s["crush_spatial"]
        if cs["events"]:
            cs["either"] = float(np.clip(either + off[r.name], 0, 1))
            cs["uniform_either"] = uniform
    return runs


C14_PARTS = ("mainly along diagonals and shear plane", "enriched over uniform spreading (context)")


def test_c14_passing_world():
    v = claim(c14_world(SEEDS3, 0.6, 0.02), "C14")
    assert parts(v) == dict.fromkeys(C14_PARTS, "pass") and v.verdict == "pass"


def test_c14_the_literal_reading_decides():
    """35 % in the bands against 27 % uniform (the default run's numbers): enriched, but not
    "mainly" there. The claim fails; the page says which reading decides and what the other
    gives."""
    v = claim(c14_world(SEEDS3, 0.35, 0.02), "C14")
    assert parts(v) == {C14_PARTS[0]: "fail", C14_PARTS[1]: "pass"} and v.verdict == "fail"
    assert "35% of the events in the bands" in v.ours and "(> 50% decides: fail)" in v.ours
    assert "(context: pass)" in v.ours
    assert "decides the verdict" in v.parts[0].detail and "does not decide" in v.parts[1].detail
    # and the other way round: more than half in the bands, though bands covering 70 % of the
    # section would take that much of uniformly spread crushing
    v = claim(c14_world(SEEDS3, 0.6, 0.02, uniform=0.7), "C14")
    assert parts(v) == {C14_PARTS[0]: "pass", C14_PARTS[1]: "fail"} and v.verdict == "pass"


def test_c14_at_half_under_scatter_is_inconclusive():
    v = claim(c14_world(SEEDS3, 0.5, 0.03), "C14")
    assert parts(v)[C14_PARTS[0]] == "inconclusive" and v.verdict == "inconclusive"


@pytest.mark.parametrize("either,want", [(0.52, "pass"), (0.48, "fail")])
def test_c14_near_half(either, want):
    v = claim(c14_world(SEEDS3, either, 0.003), "C14")
    assert parts(v)[C14_PARTS[0]] == want and v.verdict == want


@pytest.mark.parametrize("either,want", [(0.6, "pass"), (0.52, "inconclusive"), (0.4, "fail")])
def test_c14_one_seed_uses_the_binomial_error_of_its_events(either, want):
    """One seed, 333 events pooled over 150 and 200 kPa: binomial SE ≈ 2.7 %."""
    v = claim(c14_world((1,), either, 0.0), "C14")
    assert parts(v)[C14_PARTS[0]] == want and v.verdict == want
    assert parts(v)[C14_PARTS[1]] == "pass"                      # 0.4 / 0.27 = 1.48, SE ≈ 0.1
    for p in v.parts:
        assert p.comparisons[0].sd_source == "binomial error of the events (one seed)"
        assert p.comparisons[0].se == pytest.approx(np.sqrt(either * (1 - either) / 333)
                                                    / (1 if p.name == C14_PARTS[0] else 0.27), rel=0.01)


def test_the_yz_rose_is_the_vertical_section_across_the_shear():
    """C12's second plane: θ from +y towards +z, so a vertical normal lies at 90° as in x–z;
    the summaries carry it beside x–z and x–y."""
    from analysis import fabric, summarise
    n = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])
    c, v = fabric.rose(n, [3.0, 2.0, 1.0], "yz")
    assert v[9] == pytest.approx(3.0) and v[0] == pytest.approx(2.0)      # z at 90°, y at 0°
    assert np.count_nonzero(np.isfinite(v)) == 4                          # x has no direction in y–z
    assert set(summarise.ROSE_PLANES) == {"xz", "yz", "xy"}
