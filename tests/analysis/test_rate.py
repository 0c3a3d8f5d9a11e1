"""analysis.rate: the rate-independence verdict is analysis.protocol's ensemble test between
the default rate and half of it, on synthetic seed ensembles built to show no effect, to
differ, and with one seed a side (too few seeds: no threshold stands in for the scatter)."""
from __future__ import annotations

import json

import pytest

from analysis import protocol, rate
from analysis.manifest import run_of


def summary(seed, peak, residual=0.55, dh_mm=-0.5, crushed=None):
    """The summary keys the rate measures read (analysis.summarise's layout)."""
    s = {"format": "crushbox.shear_summary", "seed": seed, "sigma_kPa": 150.0,
         "unbreakable": crushed is None, "q0_MPa": None if crushed is None else 3.0,
         "peak": {"ratio": peak, "displacement_m": 4e-3}, "residual": {"ratio": residual},
         "height_change": {"final_m": dh_mm * 1e-3}}
    if crushed is not None:
        s["crushing"] = {"crushed_fraction": crushed, "crushed_fraction_by": []}
    return s


JITTER = (-0.01, 0.0, 0.01, 0.005, -0.005)   # seed-to-seed scatter of peak τ/σ, the same on both sides


def ensemble(peak, n=5, **kw):
    return [summary(k + 1, peak + JITTER[k], **kw) for k in range(n)]


def test_no_effect_when_the_means_agree_within_two_standard_errors():
    v = rate.verdict(ensemble(0.70), ensemble(0.702))
    assert v["verdict"] == "no effect" and v["seeds"] == [5, 5]
    peak = next(m for m in v["measures"] if m["measure"] == "peak_ratio")
    assert peak["verdict"] == "no effect" and abs(peak["difference_in_se"]) < 2
    # residual and height change have no scatter and equal means: no effect, not "differs"
    assert {m["measure"]: m["verdict"] for m in v["measures"]} == {
        "peak_ratio": "no effect", "residual_ratio": "no effect", "final_height_change_mm": "no effect"}


def test_differs_when_the_halved_rate_moves_the_mean():
    v = rate.verdict(ensemble(0.70), ensemble(0.74))
    assert v["verdict"] == "differs"
    peak = next(m for m in v["measures"] if m["measure"] == "peak_ratio")
    assert peak["difference"] == pytest.approx(0.04) and peak["difference_in_se"] > 2
    assert "peak_ratio" in v["reason"]


def test_one_seed_a_side_is_too_few_seeds_whatever_the_difference():
    for halved in (0.70, 0.80):      # equal or 14 % apart: one run cannot tell an effect from scatter
        v = rate.verdict([summary(1, 0.70)], [summary(1, halved)])
        assert v["verdict"] == "too few seeds" and v["seeds"] == [1, 1]
        assert {m["verdict"] for m in v["measures"]} == {"too few seeds"}
        assert "at least 2 a side" in v["reason"]


def test_crushed_fraction_is_a_measure_of_breakable_groups():
    v = rate.verdict(ensemble(0.6, crushed=0.30), ensemble(0.6, crushed=0.30))
    assert [m["measure"] for m in v["measures"]] == list(rate.RATE_MEASURES)


def test_not_evaluable_without_the_halved_rate():
    v = rate.verdict(ensemble(0.70), [])
    assert v["verdict"] == "not evaluable" and "0.5×" in v["reason"]


def test_the_test_is_protocols():
    """One definition: the verdict of every measure is protocol.ensemble_test's."""
    a, b = ensemble(0.70), ensemble(0.74)
    cell = lambda ss: protocol.keyed(protocol.table(ss))[("unbreakable", 150.0, "peak_ratio")]  # noqa: E731
    d, se, verdict = protocol.ensemble_test(cell(a), cell(b))
    peak = next(m for m in rate.verdict(a, b)["measures"] if m["measure"] == "peak_ratio")
    assert (peak["difference"], peak["se_difference"], peak["verdict"]) == (d, se, verdict)


def test_study_groups_runs_by_factor_and_seed(tmp_path):
    """Manifest runs to cells: aliases (same seed) count once; a rate run without a velocity
    factor is refused rather than taken for the default rate."""
    runs = []
    for seed in (1, 2):
        for f, peak in ((1.0, 0.70), (0.5, 0.71)):
            path = tmp_path / f"s{seed}_x{f:g}.json"
            path.write_text(json.dumps(summary(seed, peak + 0.01 * seed)))
            runs.append(run_of({"name": f"rate_unbreakable_s150_x{f:g}_seed{seed}", "kind": "rate",
                                "group": "unbreakable", "sigma_kPa": 150, "seed": seed, "velocity_factor": f,
                                "result": str(tmp_path / "unused.h5"), "summary": str(path)}, "test", 0))
    alias = run_of(dict(runs[0].entry, name="alias_of_seed1"), "test", 0)
    (cell,) = rate.study(runs + [alias])
    assert sorted(cell["factors"]) == [0.5, 1.0]
    assert [r.seed for r in cell["factors"][1.0]] == [1, 2]
    assert cell["verdict"]["seeds"] == [2, 2]
    bad = run_of({k: v for k, v in runs[0].entry.items() if k != "velocity_factor"}, "test", 0)
    with pytest.raises(SystemExit, match="velocity_factor"):
        rate.study([bad])
