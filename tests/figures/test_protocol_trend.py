"""figures/protocol_trend.py: measures of protocol tables against a study parameter."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from analysis import protocol

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "figures" / "protocol_trend.py"


def table_csv(path: Path, cells: dict[str, tuple[float, float]], n: int = 3) -> Path:
    """A protocol table of one cell (unbreakable, 250 kPa): {measure: (mean, se)}."""
    rows = [{"group": "unbreakable", "sigma_kPa": 250.0, "measure": m, "unit": "-", "n": n, "mean": mean,
             "sd": se * n ** 0.5, "se": se, "seeds": " ".join(map(str, range(1, n + 1)))}
            for m, (mean, se) in cells.items()]
    path.write_text(protocol.to_csv(rows))
    return path


def spec(files: dict[str, Path], measures=("w",), log_x=True) -> dict:
    return {"x_label": "shear velocity [mm/s]", "log_x": log_x, "measures": list(measures),
            "lines": [{"label": "x 1", "points": [{"table": "a", "x": 200, "file": str(files["a"])},
                                                  {"table": "b", "x": 100, "file": str(files["b"])}]},
                      {"label": "x 0.1", "points": [{"table": "c", "x": 200, "file": str(files["c"])}]}]}


def run(tmp_path: Path, s) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(SCRIPT), "--spec", s if isinstance(s, str) else json.dumps(s),
                           "-o", str(tmp_path / "t.png"), "--md", str(tmp_path / "t.md"), "--title", "T"],
                          capture_output=True, text=True)


@pytest.fixture
def files(tmp_path):
    return {"a": table_csv(tmp_path / "a.csv", {"w": (0.182, 0.0026), "q": (1.79, 0.01)}),
            "b": table_csv(tmp_path / "b.csv", {"w": (0.154, 0.0008), "q": (1.62, 0.02)}),
            "c": table_csv(tmp_path / "c.csv", {"w": (0.111, 0.0027), "q": (1.35, 0.01)}, n=5)}


def test_every_point_is_plotted_and_listed_with_its_file(tmp_path, files):
    r = run(tmp_path, spec(files, measures=("w", "q")))
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "t.png").stat().st_size > 0 and (tmp_path / "t.pdf").stat().st_size > 0
    rows = [l for l in (tmp_path / "t.md").read_text().splitlines() if l.startswith("| x ")]
    # one row per point and measure, in the spec's order, with the table's n, mean and se
    assert len(rows) == 3 * 2
    assert rows[0].split(" | ")[1:9] == ["a", "200", "unbreakable", "250", "w [-]", "3", "0.182", "0.0026"]
    assert rows[3].split(" | ")[1:9] == ["b", "100", "unbreakable", "250", "q [-]", "3", "1.62", "0.02"]
    assert rows[5].split(" | ")[1:9] == ["c", "200", "unbreakable", "250", "q [-]", "5", "1.35", "0.01"]
    assert all(f"`{files[r.split(' | ')[1]]}`" in r for r in rows)


@pytest.mark.parametrize("bad, key", [
    (lambda s: s.update(measures=[]), "'measures'"),
    (lambda s: s["lines"][0]["points"][0].update(x="fast"), "lines[0].points[0]"),
    (lambda s: s["lines"][1]["points"][0].update(x=0), "lines[1].points[0].x"),
    (lambda s: s.pop("x_label"), "'x_label'"),
])
def test_a_bad_spec_names_the_key_and_writes_nothing(tmp_path, files, bad, key):
    s = spec(files)
    bad(s)
    r = run(tmp_path, s)
    assert r.returncode == 2 and "--spec" in r.stderr and key in r.stderr, r.stderr
    assert not list(tmp_path.glob("t.*"))
    r = run(tmp_path, "{not json")
    assert r.returncode == 2 and "--spec" in r.stderr


def test_a_missing_measure_or_file_names_the_file_and_writes_nothing(tmp_path, files):
    r = run(tmp_path, spec(files, measures=("w", "peak_ratio")))
    assert r.returncode == 2 and str(files["a"]) in r.stderr and "peak_ratio" in r.stderr, r.stderr
    files["b"] = tmp_path / "missing.csv"
    r = run(tmp_path, spec(files))
    assert r.returncode == 2 and "missing.csv" in r.stderr
    assert not list(tmp_path.glob("t.*"))
