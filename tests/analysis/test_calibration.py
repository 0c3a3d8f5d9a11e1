"""The checker's claim-level false-pass and false-fail rates, measured by simulation through
its own verdict code (analysis/claims/calibration.py), in null worlds with unequal scatter.

Scatter: per comparison a seed sd drawn log-uniformly over a 25:1 range (the comparisons of
one part differ widely in scatter: docs/claims.md, "Calibration"), 2, 3 and 5 seeds, 4, 20 and 75 comparisons
per part (C12 has 75). Each rate must be at most alpha plus three Monte-Carlo standard
errors. The rates measured here are written in docs/claims.md ("Calibration").
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from analysis.claims.calibration import MARGIN, Spec, null_table, rates, render_null, unequal_sds as sds

ALPHA = 0.025
CFG = {"ensemble": {"alpha": ALPHA, "fallback_sd": {}}}


def bound(r: dict) -> float:
    return ALPHA + 3 * math.sqrt(ALPHA * (1 - ALPHA) / r["draws"])


@pytest.fixture(scope="module")
def table():
    return {(r["comparisons"], r["seeds"]): r for r in null_table(seed=0)}


@pytest.mark.parametrize("n", [2, 3, 5])
@pytest.mark.parametrize("k", [4, 20, 75])
def test_false_pass_at_the_edge_of_the_null(table, n, k):
    """One statement at its margin (not shown to hold), the others far on the pass side:
    the intersection-union test passes the claim at most alpha of the time."""
    r = table[(k, n)]["false_pass"]
    assert r["pass"] <= bound(r), r


@pytest.mark.parametrize("n", [2, 3, 5])
@pytest.mark.parametrize("k", [4, 20, 75])
def test_false_fail_at_the_edge_of_the_null(table, n, k):
    """Every comparison, statements and reversal checks, at −margin (not shown to fail),
    in two parts of one claim: Holm over the claim fails it at most alpha of the time."""
    r = table[(k, n)]["false_fail"]
    assert r["fail"] <= bound(r), r


def test_the_rate_table_renders_every_cell(table):
    text = render_null(list(table.values()))
    assert text.count("\n| ") == 1 + 9 and "false pass" in text


def test_the_pass_null_with_every_statement_at_its_margin_passes_far_less_than_alpha():
    rng = np.random.default_rng(3)
    specs = [Spec(MARGIN, x, MARGIN) for x in sds(4, rng)]
    r = rates([specs], 3, 2000, rng, CFG)
    assert r["pass"] <= 0.005, r


@pytest.mark.parametrize("lo_edge", [True, False])
def test_bands_at_the_edges(lo_edge):
    """A band statement (C4's "about 20 %", C9's "straight"): at its inner edge it passes at
    most alpha of the time; at its outer edge it fails at most alpha of the time."""
    rng = np.random.default_rng(11 + lo_edge)
    band, sd = (0.1, 0.3), 0.03
    inner = band[0] + MARGIN / 10 if lo_edge else band[1] - MARGIN / 10
    outer = band[0] - MARGIN / 10 if lo_edge else band[1] + MARGIN / 10
    r = rates([[Spec(inner, sd, MARGIN / 10, band)]], 3, 2000, rng, CFG)
    assert r["pass"] <= bound(r), r
    r = rates([[Spec(outer, sd, MARGIN / 10, band)]], 3, 2000, rng, CFG)
    assert r["fail"] <= bound(r), r


def test_a_wide_cell_beside_narrow_ones_keeps_its_own_false_pass_rate():
    """The case that pooling got wrong: 19 narrow comparisons far on the pass side and one
    with 5x their sd at its margin. Judged on its own scatter the claim's false-pass rate is
    alpha, not the 8 % that borrowing the narrow ones' scatter gave."""
    rng = np.random.default_rng(21)
    specs = [Spec(MARGIN, 5.0, MARGIN)] + [Spec(MARGIN + 40.0, 1.0, MARGIN) for _ in range(19)]
    r = rates([specs], 3, 2000, rng, CFG)
    assert r["pass"] <= bound(r), r


def test_power_in_a_world_of_clear_effects():
    """The other side of the calibration: effects of 4 sd on 5 seeds pass nearly always, and
    effects of −4 sd fail nearly always, with 20 comparisons in the claim."""
    rng = np.random.default_rng(31)
    s = sds(20, rng)
    r = rates([[Spec(MARGIN + 4 * x, x, MARGIN) for x in s]], 5, 300, rng, CFG)
    assert r["pass"] >= 0.8, r
    r = rates([[Spec(-MARGIN - 4 * x, x, MARGIN) for x in s]], 5, 300, rng, CFG)
    assert r["fail"] >= 0.9, r


def _report(mean, values):
    return {"ensemble": {"alpha": ALPHA, "fallback_sd": {}},
            "claims": [{"id": "CX", "verdict": "pass", "parts": [{"comparisons": [
                {"mean": mean, "values": values, "margin": 0.0, "band": None, "only_fails": False}]}]}]}


def test_power_table_in_an_observed_world():
    from analysis.claims.calibration import power_table
    clear = power_table(_report(1.0, {"1": 0.95, "2": 1.0, "3": 1.05}), [3], 200)[0][3]
    assert clear["pass"] == 1.0
    null = power_table(_report(0.0, {"1": -0.1, "2": 0.0, "3": 0.1}), [3], 400)[0][3]
    assert null["pass"] <= 0.08 and null["fail"] <= 0.08


def test_calibration_cli_bad_input_exit_2(tmp_path, capsys):
    from analysis.claims.calibration import main
    bad = tmp_path / "claims.json"
    bad.write_text("{not json")
    assert main(["--claims", str(bad)]) == 2
    assert "claims.json" in capsys.readouterr().err
    out = tmp_path / "power.md"
    good = tmp_path / "good.json"
    good.write_text(json.dumps(_report(1.0, {"1": 0.9, "2": 1.0, "3": 1.1})))
    assert main(["--claims", str(good), "--seeds", "3", "--draws", "20", "--out", str(out)]) == 0
    assert "| CX | pass | 1 | 100% / 0% |" in out.read_text()


@pytest.mark.parametrize("kind", ["normal", "t3", "skew", "strong-skew"])
def test_every_noise_has_zero_mean_and_unit_variance(kind):
    from analysis.claims.calibration import noise
    x = noise(np.random.default_rng(1), 200_000, kind)
    assert abs(x.mean()) < 0.02 and abs(x.var() - 1) < 0.08
