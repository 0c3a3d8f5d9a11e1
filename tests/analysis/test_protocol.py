"""analysis.protocol: seed-ensemble statistics and the ensemble test of docs/protocol.md."""
from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from analysis import metrics
from analysis import protocol


def summary(seed, peak, unbreakable=True, dh=0.5e-3, crushed=(0.1, 0.2)):
    s = {"format": "crushbox.shear_summary", "seed": seed, "sigma_kPa": 250.0, "unbreakable": unbreakable,
         "q0_MPa": None if unbreakable else 5.5,
         "peak": {"ratio": peak, "displacement_m": 6e-3}, "residual": {"ratio": 0.6},
         "height_change": {"final_m": dh}, "inertial_number": {"median": 2e-3}, "wall_time_s": 600.0}
    if not unbreakable:
        s["crushing"] = {"crushed_fraction_by": [{"displacement_m": 0.0, "fraction": 0.0},
                                                 {"displacement_m": 8.8e-3, "fraction": crushed[0]},
                                                 {"displacement_m": 17.6e-3, "fraction": crushed[1]}],
                         "onset_displacement_m": 1e-3, "first_event_displacement_m": 1e-5,
                         "crushed_twice_fraction": 0.0, "events_by_generation": [30, 10, 0]}
        s["engine_balances"] = {"damping_work_fraction": 0.5, "growth_work_J": 1.5, "wall_work_J": 6.0}
    return s


def test_table_matches_numpy_statistics():
    peaks = [0.71, 0.68, 0.74, 0.70, 0.69]
    rows = protocol.table([summary(k + 1, p) for k, p in enumerate(peaks)])
    r = next(r for r in rows if r["measure"] == "peak_ratio")
    assert r["n"] == 5 and r["seeds"] == "1 2 3 4 5"
    assert r["mean"] == pytest.approx(np.mean(peaks), rel=1e-12)
    assert r["sd"] == pytest.approx(np.std(peaks, ddof=1), rel=1e-12)
    assert r["se"] == pytest.approx(np.std(peaks, ddof=1) / math.sqrt(5), rel=1e-12)
    dh = next(r for r in rows if r["measure"] == "final_height_change_mm")
    assert dh["mean"] == pytest.approx(0.5) and dh["unit"] == "mm"
    # an unbreakable run has no crushing measures
    assert not any(r["measure"].startswith("crushed") for r in rows)


def test_breakable_measures_at_the_snapshot_displacements():
    rows = protocol.table([summary(1, 0.7, False, crushed=(0.1, 0.3)), summary(2, 0.7, False, crushed=(0.2, 0.5))])
    names = {r["measure"]: r for r in rows}
    assert names["crushed_fraction_by_8.8mm"]["mean"] == pytest.approx(0.15)
    assert names["crushed_fraction_by_17.6mm"]["mean"] == pytest.approx(0.4)
    assert "crushed_fraction_by_0mm" not in names
    assert names["onset_mm"]["mean"] == pytest.approx(1.0)
    assert {r["group"] for r in rows} == {"q5.50"}


def test_growth_work_missing_volume_and_children_share_of_the_crushes():
    s = summary(1, 0.7, False)
    s["volume_balance"] = 0.98
    m = protocol.measures(s)
    assert m["solid_volume_missing_fraction"][0] == pytest.approx(0.02)
    assert m["growth_work_fraction"][0] == pytest.approx(0.25)   # 1.5 J of 6 J
    assert m["child_crush_share"][0] == pytest.approx(0.25)      # 10 of 40 events
    s["engine_balances"]["wall_work_J"] = 0.0
    s["crushing"]["events_by_generation"] = [0, 0, 0]
    m = protocol.measures(s)
    assert m["growth_work_fraction"][0] is None and m["child_crush_share"][0] is None


def test_the_servo_deviation_is_a_measure_where_the_summary_has_it():
    s = summary(1, 0.7, False)
    assert protocol.measures(s)["servo_mean_abs_deviation"][0] is None
    s["servo"] = {"mean_abs_deviation": 0.078}
    assert protocol.measures(s)["servo_mean_abs_deviation"] == (0.078, "-")


def test_an_unbreakable_run_carries_the_weibull_expectation_of_its_stress_histories():
    s = summary(1, 0.7, True)
    assert not any(k.startswith("weibull_crushed") for k in protocol.measures(s))   # older summaries
    s["stress_history"] = {"originals": 3611, "weibull_crushed_fraction": {"3.00": 0.031, "5.50": 0.006}}
    m = protocol.measures(s)
    assert m["weibull_crushed_q3.00"] == (0.031, "-") and m["weibull_crushed_q5.50"] == (0.006, "-")
    b = summary(1, 0.7, False)
    b["stress_history"] = s["stress_history"]   # a breakable run's histories end at its crushes
    assert not any(k.startswith("weibull_crushed") for k in protocol.measures(b))


def _write(tmp_path, name, peaks):
    p = tmp_path / name
    p.write_text(protocol.to_csv(protocol.table([summary(k + 1, x) for k, x in enumerate(peaks)])))
    return str(p)


def test_compare_no_effect_differs_and_too_few_seeds(tmp_path):
    rng = np.random.default_rng(1)
    base = list(0.70 + 0.02 * rng.standard_normal(6))
    a = _write(tmp_path, "a.csv", base)
    same = _write(tmp_path, "same.csv", [x + 0.001 for x in base])   # 0.001 << 2 se (~0.016)
    far = _write(tmp_path, "far.csv", [x + 0.10 for x in base])      # 0.10 >> 2 se
    one = _write(tmp_path, "one.csv", base[:1])
    verdict = lambda b: {r["measure"]: r for r in protocol.compare(protocol.read_table(a), protocol.read_table(b))}
    assert verdict(same)["peak_ratio"]["verdict"] == "no effect"
    v = verdict(far)["peak_ratio"]
    assert v["verdict"] == "differs"
    assert v["difference"] == pytest.approx(0.10, rel=1e-4)
    assert v["se_difference"] == pytest.approx(math.sqrt(2) * np.std(base, ddof=1) / math.sqrt(6), rel=1e-4)
    assert verdict(one)["peak_ratio"]["verdict"] == "too few seeds"
    # a measure without scatter (the same value in every seed): equal is no effect, unequal differs
    zero = verdict(same)["residual_ratio"]
    assert zero["se_difference"] == 0.0 and zero["verdict"] == "no effect"


def test_cli_writes_tables_and_refuses_a_foreign_file(tmp_path, capsys):
    files = []
    for k, p in enumerate([0.7, 0.72]):
        f = tmp_path / f"s{k}.json"
        f.write_text(json.dumps(summary(k + 1, p)))
        files.append(str(f))
    out = tmp_path / "t.csv"
    assert protocol.main(["table", *files, "-o", str(out), "--md", str(tmp_path / "t.md")]) == 0
    rows = list(csv.DictReader(out.open()))
    assert {r["measure"] for r in rows} >= {"peak_ratio", "residual_ratio"}
    assert "| unbreakable | 250 | peak_ratio [-] | 2 |" in (tmp_path / "t.md").read_text()
    bad = tmp_path / "bad.json"
    bad.write_text("{}")
    assert protocol.main(["table", str(bad), "-o", str(tmp_path / "x.csv")]) == 2
    assert "bad.json" in capsys.readouterr().err
    assert not (tmp_path / "x.csv").exists()


def test_crushed_fraction_by_counts_originals_up_to_the_displacement():
    u = np.array([0.0, 1e-3, 8.8e-3, 9e-3])
    gen = np.array([0, 0, 0, 1])
    assert metrics.crushed_fraction_by(u, gen, 10, 8.8e-3) == pytest.approx(0.3)   # the event at 8.8 counts
    assert metrics.crushed_fraction_by(u, gen, 10, 17.6e-3) == pytest.approx(0.3)  # a child's event does not
    assert metrics.crushed_fraction_by(u, gen, 10, 0.5e-3) == pytest.approx(0.1)


def test_start_of_shear_overshoot_and_trailing_wall_share():
    W, H = 0.088, 0.056
    u = np.linspace(0.0, 1e-3, 201)
    tau = np.where(u <= 0.05e-3, 2.0, 1.0) * 250e3          # overshoot in the first 0.05 mm
    ev_u = np.array([1e-5, 2e-5, 3e-5, 0.4e-3, 0.9e-3])
    gen = np.array([0, 0, 0, 1, 0])
    pos = np.array([[-W / 2 + 1e-5 + 0.002, 0, 0.04],    # at the trailing wall, upper half
                    [-W / 2 + 2e-5 + 0.004, 0, 0.05],    # at the wall
                    [0.0, 0, 0.04],                      # mid-box
                    [-W / 2, 0, 0.04],                   # a child's crush: not counted
                    [-W / 2, 0, 0.04]])                  # after the window
    st = metrics.start_of_shear(u, tau, 250e3, ev_u, gen, pos, W, H / 2, 5e-3)
    assert st["max_ratio_in_window"] == pytest.approx(2.0)
    assert st["crushes_in_window"] == 3
    assert st["trailing_wall_share"] == pytest.approx(2 / 3)
    assert st["uniform_trailing_wall_share"] == pytest.approx(5e-3 / W)   # all three in the upper half
    empty = metrics.start_of_shear(u, tau, 250e3, np.array([]), np.array([]), np.zeros((0, 3)), W, H / 2, 5e-3)
    assert empty["crushes_in_window"] == 0 and empty["trailing_wall_share"] is None


def with_curves(s, u_end_mm, slope):
    """A summary with straight-line curves: τ = slope·u·σ, Δh = u/10, originals crushed = 10 per mm,
    crush events of every generation 20 per mm (a cascade: the children crush as often)."""
    u = np.linspace(0.0, u_end_mm, 41) * 1e-3
    s = dict(s, axial_stress_Pa=250e3, particles={"original_count": 1000})
    s["curves"] = {"shear_displacement_m": u.tolist(), "shear_stress_Pa": (slope * u * 1e3 * 250e3).tolist(),
                   "height_change_m": (u / 10).tolist(), "crushed_originals": (10 * u * 1e3).tolist(),
                   "crush_events_total": (20 * u * 1e3).tolist()}
    return s


def test_curves_are_seed_means_with_standard_errors_up_to_the_shortest_run():
    runs = [with_curves(summary(1, 0.7, False), 2.0, 0.1), with_curves(summary(2, 0.7, False), 1.5, 0.3),
            with_curves(summary(3, 0.7), 2.0, 0.2)]
    rows = protocol.curves(runs)
    q = {(r["measure"], r["shear_displacement_mm"]): r for r in rows if r["group"] == "q5.50"}
    grid = sorted({u for _, u in q})
    assert len(grid) == protocol.CURVE_POINTS and grid[-1] == pytest.approx(1.5)  # the shorter seed's end
    end = q[("stress_ratio", grid[-1])]
    assert end["n"] == 2 and end["mean"] == pytest.approx(0.2 * 1.5)
    assert end["se"] == pytest.approx(np.std([0.15, 0.45], ddof=1) / math.sqrt(2))
    assert q[("crushed_fraction", grid[-1])]["mean"] == pytest.approx(0.015)
    assert q[("particles_per_original", grid[-1])]["mean"] == pytest.approx(1 + 3 * 30 / 1000)  # 30 events by 1.5 mm
    assert q[("height_change_mm", grid[-1])]["mean"] == pytest.approx(0.15)
    # one seed: a mean and no standard error; an unbreakable cell has no crushed fraction
    u = [r for r in rows if r["group"] == "unbreakable"]
    assert {r["measure"] for r in u} == {"stress_ratio", "height_change_mm"} and all(r["se"] is None for r in u)


def test_curves_round_trip_through_csv(tmp_path):
    rows = protocol.curves([with_curves(summary(k, 0.7), 2.0, 0.1 * k) for k in (1, 2)])
    p = tmp_path / "c.csv"
    p.write_text(protocol.to_csv(rows, protocol.CURVE_FIELDS))
    c = protocol.read_curves(str(p))[("unbreakable", 250.0, "stress_ratio")]
    assert len(c["u"]) == protocol.CURVE_POINTS and c["n"] == 2
    assert c["mean"][-1] == pytest.approx(0.15 * 2.0, rel=1e-5)
    with pytest.raises(ValueError, match="not a protocol curves table"):
        protocol.read_curves(_write(tmp_path, "t.csv", [0.7, 0.7]))
