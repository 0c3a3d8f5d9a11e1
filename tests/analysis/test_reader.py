"""analysis.reader keyed on a result's format_version (docs/shear.md, "Format versions"): a
current file with every item, a version-1 file without the items version 1 added along the
way, a current file missing one of them, and a version this reader does not know."""
from __future__ import annotations

import json
import re
from pathlib import Path

import h5py
import numpy as np
import pytest

from analysis import reader, summarise
from test_summarise import make_result

REPO = Path(__file__).resolve().parents[2]


def current_result(path: Path) -> Path:
    """test_summarise's synthetic result (a version-1 file) with every item the current layout
    requires, at the current version."""
    make_result(path)
    with h5py.File(path, "a") as f:
        f.attrs["format_version"] = np.int64(reader.FORMAT_VERSION)
        f.attrs["prepared_stiffness_scale"] = 1.0
        s = f["series"]
        n = len(s["shear_displacement"])
        for c in reader.SERIES_COLUMNS:
            if c not in s:
                s[c] = np.zeros(n)
        s["shear_stress_lower_box"][...] = s["shear_stress_nominal"][()]
        f.create_group("crushing").attrs.update(
            mass_initial=1.0, mass_final=1.0, volume_initial=1.0, volume_final=1.0, missing_volume=0.0,
            growing_children=0, wall_work=2.0, damping_work=-0.2, growth_work_total=0.0,
            kinetic_energy_injected_total=0.0, kinetic_energy_injected_max=0.0, smallest_diameter=1e-3,
            smallest_inertial_number=1e-4)
        for g in [f["snapshots"][k] for k in f["snapshots"]] + [f["final"]]:
            p = g["particles"]
            p["parent"] = np.full(len(p["id"]), -1, dtype=np.int64)
    return path


def drop(path: Path, item: str) -> None:
    """Removes one of reader.LATER_ITEMS ("particles/parent": from every snapshot and /final)."""
    with h5py.File(path, "a") as f:
        if item.startswith("/@"):
            del f.attrs[item[2:]]
        elif item == "particles/parent":
            for g in [f["snapshots"][k] for k in f["snapshots"]] + [f["final"]]:
                del g["particles/parent"]
        else:
            del f[item]


def test_the_version_matches_the_engines():
    header = (REPO / "engine/src/crushbox/io/shear_state.hpp").read_text()
    m = re.search(r"kShearFormatVersion = (\d+);", header)
    c = re.search(r"kVersionCompleteLayout = (\d+);", header)
    assert m and c
    assert int(m.group(1)) == reader.FORMAT_VERSION and int(c.group(1)) == reader.COMPLETE_LAYOUT_VERSION


def test_a_current_file_is_read(tmp_path):
    res = current_result(tmp_path / "r.h5")
    r = reader.load_result(res)
    assert r.format_version == reader.FORMAT_VERSION
    assert r.crushing_summary["wall_work"] == 2.0 and len(r.stress_history["q_max"]) == 8
    assert "parent" in r.final.particles and "parent" in r.snapshots[0].particles
    out = tmp_path / "s.json"
    assert summarise.main([str(res), "-o", str(out)]) == 0
    s = json.loads(out.read_text())
    assert s["lower_box"]["peak"]["tau_Pa"] == s["peak"]["tau_Pa"]
    assert s["engine_balances"]["damping_work_fraction"] == pytest.approx(0.1)


def test_a_version_1_file_without_the_later_items_is_read(tmp_path):
    res = current_result(tmp_path / "r.h5")
    for item in reader.LATER_ITEMS:
        drop(res, item)
    with h5py.File(res, "a") as f:
        f.attrs["format_version"] = np.int64(1)
    r = reader.load_result(res)
    assert r.format_version == 1
    assert r.crushing_summary == {} and r.stress_history == {}
    assert len(r.crush_events["step"]) == 0 and r.crush_events["child_ids"].shape == (0, 4)
    assert "shear_stress_lower_box" not in r.series and "parent" not in r.final.particles
    out = tmp_path / "s.json"
    assert summarise.main([str(res), "-o", str(out)]) == 0
    s = json.loads(out.read_text())
    # what the engine of before assumed: no balances, the run's own stiffness when prepared
    assert s["lower_box"] is None and s["engine_balances"] is None and s["stress_history"] is None
    assert s["prepared_stiffness_scale"] == s["stiffness_scale"] == 1.0
    assert s["crushing"]["events"] == 0


@pytest.mark.parametrize("item", reader.LATER_ITEMS)
def test_a_current_file_missing_a_later_item_is_refused_naming_it(tmp_path, capsys, item):
    res = current_result(tmp_path / "r.h5")
    drop(res, item)
    with pytest.raises(ValueError) as e:
        reader.load_result(res)
    msg = str(e.value)
    assert msg.startswith(f"{res}: ")
    name = item.rsplit("/", 1)[-1].removeprefix("@")
    assert name in msg and f"format_version {reader.COMPLETE_LAYOUT_VERSION}" in msg
    out = tmp_path / "s.json"
    assert summarise.main([str(res), "-o", str(out)]) == 2
    assert str(res) in capsys.readouterr().err and not out.exists()


def test_a_current_series_missing_any_column_is_refused(tmp_path):
    res = current_result(tmp_path / "r.h5")
    drop(res, "/series/porosity")
    with pytest.raises(ValueError, match=r"/series lacks porosity"):
        reader.load_result(res)


@pytest.mark.parametrize("version, says", [
    (reader.FORMAT_VERSION + 1, f"attribute format_version = {reader.FORMAT_VERSION + 1}: written by a newer engine"),
    (0, "attribute format_version = 0 is not a version"),
    (None, "no attribute format_version"),
])
def test_an_unknown_version_is_refused_naming_the_file_and_the_attribute(tmp_path, capsys, version, says):
    res = current_result(tmp_path / "r.h5")
    with h5py.File(res, "a") as f:
        if version is None:
            del f.attrs["format_version"]
        else:
            f.attrs["format_version"] = np.int64(version)
    with pytest.raises(ValueError) as e:
        reader.load_result(res)
    assert str(e.value).startswith(f"{res}: {says}")
    out = tmp_path / "s.json"
    assert summarise.main([str(res), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"{res}: {says}" in err and not out.exists()
