"""analysis.summarise on a small synthetic result file written in the engine's layout
(docs/shear.md "HDF5 layout"), with values chosen so every summary number is known. The file
is a version-1 one, which may lack the items version 1 added along the way; test_reader.py
completes it to the current version."""
from __future__ import annotations

import json
import math

import h5py
import numpy as np
import pytest

from analysis import summarise

W, H = 0.088, 0.056


def _snap(g, u, n_part=8):
    g.attrs.update(target_displacement=u, shear_displacement=u, step=1)
    c = g.create_group("contacts")
    normals = np.array([[0, 0, 1.0], [1.0, 0, 0], [0, 0, 1.0]])
    c["normal"] = normals
    c["fn"] = np.array([3.0, 1.0, 100.0])
    c["ft"] = np.array([[0.3, 0, 0], [0, 0, 0.1], [5.0, 0, 0]])
    c["wall"] = np.array([-1, -1, 7])
    for k in ("id_i", "id_j"):
        c[k] = np.array([0, 1, 2])
    for k in ("point", "moment"):
        c[k] = np.zeros((3, 3))
    c["overlap"] = np.zeros(3)
    p = g.create_group("particles")
    p["id"] = np.arange(n_part)
    p["x"] = np.zeros((n_part, 3))
    p["r"] = np.full(n_part, 2.5e-3)
    p["generation"] = np.zeros(n_part, dtype=np.int32)


def make_result(path, crush=True):
    u = np.linspace(0, 17.6e-3, 353)
    tau = np.where(u < 5e-3, 2e7 * u, 1e5)                 # peak 1e5 Pa reached at 5 mm
    with h5py.File(path, "w") as f:
        cfg = {"axial_stress_kPa": 200.0, "shear": {"velocity_mm_s": 50.0, "ramp_mm": 0.5},
               "crushing": {"unbreakable": False, "q0_MPa": 3.0, "weibull_modulus": 3.3, "growth_ms": 7.5}}
        f.attrs.update(format="crushbox.shear_result", format_version=1, config=json.dumps(cfg),
                       seed=7, dt=1e-7, box_width=W, box_height=H)
        s = f.create_group("series")
        s["shear_displacement"] = u
        s["shear_stress_nominal"] = tau
        s["shear_stress_corrected"] = tau
        s["height"] = np.full_like(u, H)
        s["height_change"] = -1e-3 * u / u[-1]
        s["inertial_number"] = np.full_like(u, 5e-4)
        s["coordination"] = np.where(u < 0.5e-3, 4.0, 3.0)   # the ramp (0.5 mm) drops it to 3
        s["stage"] = np.full(len(u), 3, dtype=np.int32)
        ce = np.zeros((len(u), 4), dtype=np.int64)
        ce[u >= 2e-3, 0] = 2
        ce[u >= 3e-3, 1] = 1
        s["crush_events"] = ce
        f.create_group("servo").attrs.update(target_axial_stress=2e5, mean_deviation=0.001,
                                             mean_abs_deviation=0.002, max_abs_deviation=0.05, steps=10)
        f.create_group("consolidation").attrs.update(particles=8, porosity=0.45, height=H)
        snaps = f.create_group("snapshots")
        for i, uu in enumerate((0.0, 8.8e-3, 17.6e-3)):
            _snap(snaps.create_group(f"{i:03d}"), uu)
        fin = f.create_group("final")
        fin.attrs.update(shear_displacement=17.6e-3, step=9)
        p = fin.create_group("particles")
        # 6 originals left, 2 crushed into 4 + 4 children of which one crushed again (4 more)
        r = np.concatenate([np.full(6, 2.5e-3), np.full(7, 3.15e-3 / 2), np.full(4, 1.98e-3 / 2)])
        p["r"] = r
        p["generation"] = np.concatenate([np.zeros(6), np.ones(7), np.full(4, 2)]).astype(np.int32)
        p["id"] = np.arange(len(r))
        p["x"] = np.zeros((len(r), 3))
        if crush:
            e = f.create_group("crush_events")
            e["step"] = np.array([1, 2, 3])
            e["shear_displacement"] = np.array([2e-3, 2e-3, 3e-3])
            e["parent_id"] = np.array([0, 1, 10])
            e["child_ids"] = np.array([[10, 11, 12, 13], [14, 15, 16, 17], [20, 21, 22, 23]])
            e["position"] = np.array([[0, 0, H / 2], [0, 0, H / 2], [0.04, 0, 0.003]])
            e["diameter"] = np.array([5e-3, 5e-3, 3.15e-3])
            e["q"] = e["q_lim"] = np.ones(3) * 3e6
            e["generation"] = np.array([0, 0, 1])
            e["growth_work"] = np.array([1e-6, 2e-6, 3e-6])
            e["kinetic_energy_injected"] = np.array([1e-7, 1e-7, 1e-7])
            e["max_overlap_ratio"] = np.array([0.01, 0.02, 0.03])
        # 8 originals: two at their strength's scale, the others unloaded
        sh = f.create_group("stress_history")
        sh.attrs["first_step"] = 0
        sh["id"] = np.arange(8)
        sh["diameter"] = np.full(8, 3e-3)
        sh["q_max"] = np.array([3e6, 5.5e6] + [0.0] * 6)
        f.create_group("provenance").attrs.update(start_utc="2026-01-01T00:00:00Z",
                                                  end_utc="2026-01-01T01:00:30Z", threads=2)


def test_summary_numbers(tmp_path):
    res = tmp_path / "r.h5"
    make_result(res)
    out = tmp_path / "sub" / "s.json"
    assert summarise.main([str(res), "-o", str(out)]) == 0
    s = json.loads(out.read_text())
    assert s["sigma_kPa"] == 200 and s["q0_MPa"] == 3.0 and s["seed"] == 7
    assert s["peak"]["tau_Pa"] == pytest.approx(1e5) and s["peak"]["ratio"] == pytest.approx(0.5)
    assert s["peak"]["displacement_m"] == pytest.approx(5.25e-3, abs=0.3e-3)   # smoothed corner
    assert s["residual"]["tau_Pa"] == pytest.approx(1e5)
    assert s["height_change"]["final_m"] == pytest.approx(-1e-3)
    cr = s["crushing"]
    # d = d0: 1 − exp(−(Q/q0)^m) per original, over the 8 originals
    e = s["stress_history"]["weibull_crushed_fraction"]
    assert s["stress_history"]["originals"] == 8
    assert e["3.00"] == pytest.approx((1 - math.exp(-1) + 1 - math.exp(-(5.5 / 3.0) ** 3.3)) / 8)
    assert e["5.50"] == pytest.approx((1 - math.exp(-(3.0 / 5.5) ** 3.3) + 1 - math.exp(-1)) / 8)
    assert cr["events"] == 3 and cr["events_by_generation"] == [2, 1, 0, 0]
    assert cr["onset_displacement_m"] == pytest.approx(2e-3)
    # the collective onset: 1 % of 8 originals = 1 original (the child's crush does not
    # count); the first event is context
    assert cr["onset_fraction"] == 0.01 and cr["onset_originals"] == 1
    assert cr["first_event_displacement_m"] == pytest.approx(2e-3) and cr["first_step_events"] == 0
    assert s["stiffness_scale"] == 1.0 and s["inertial_number"]["median"] is not None
    assert s["coordination"] == {"initial": 4.0, "mean_after_ramp": 3.0}
    # a version-1 result without the engine's prepared_stiffness_scale was prepared at its own scale
    assert s["prepared_stiffness_scale"] == 1.0
    with h5py.File(res, "a") as f:
        f.attrs["prepared_stiffness_scale"] = 2.0
    assert summarise.main([str(res), "-o", str(out)]) == 0
    assert json.loads(out.read_text())["prepared_stiffness_scale"] == 2.0
    # the growth duration is the config's crushing.growth_ms, whatever dt
    assert s["growth_duration_s"] == pytest.approx(7.5e-3) and "growth_steps" not in s
    assert cr["crushed_fraction"] == pytest.approx(2 / 8) and cr["crushed_twice_fraction"] == pytest.approx(1 / 8)
    assert cr["growth_work_J"] == pytest.approx(6e-6)
    assert s["generation_counts"] == [6, 7, 4, 0, 0] and s["size_classes"]["counts"] == [6, 7, 4, 0, 0]
    assert s["wall_time_s"] == 3630 and s["inertial_number"]["max"] == pytest.approx(5e-4)
    sn = s["snapshots"][1]
    assert sn["contacts"] == 2 and sn["mean_normal_force_N"] == pytest.approx(2.0)   # wall excluded
    assert sn["displacement_fraction"] == pytest.approx(0.1)
    fit = sn["anisotropy"]["normal"]["xz"]
    assert fit["f0_N"] == pytest.approx(2.0) and fit["a"] == pytest.approx(0.5)
    assert fit["theta_a_deg"] == pytest.approx(90.0, abs=5.0)
    sp = s["crush_spatial"]
    assert sp["events"] == 3 and sp["shear_plane"] == pytest.approx(2 / 3)
    assert s["curves"]["crush_events_total"][-1] == 3
    assert s["params"]["smooth_mm"] == 0.5


def test_unbreakable_file_without_events(tmp_path):
    res = tmp_path / "r.h5"
    make_result(res, crush=False)
    out = tmp_path / "s.json"
    assert summarise.main([str(res), "-o", str(out)]) == 0
    s = json.loads(out.read_text())
    assert s["crushing"]["events"] == 0 and s["crushing"]["onset_displacement_m"] is None
    assert s["crush_spatial"]["either"] is None


def test_bad_input_exit_2_names_file(tmp_path, capsys):
    bad = tmp_path / "bad.h5"
    bad.write_text("not hdf5")
    out = tmp_path / "s.json"
    assert summarise.main([str(bad), "-o", str(out)]) == 2
    assert str(bad) in capsys.readouterr().err and not out.exists()
    assert summarise.main([str(tmp_path / "missing.h5"), "-o", str(out)]) == 2
