"""figures/protocol_plot.py: the plot of a protocol comparison from two curve tables."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from analysis import protocol

ROOT = Path(__file__).resolve().parents[2]


def curves_csv(path: Path, slope: float, unbreakable: bool, cascade: bool = False) -> Path:
    """Two seeds' curves; 10 originals crushed per mm and, with `cascade`, as many fragments."""
    u = np.linspace(0.0, 2e-3, 21)
    runs = []
    for seed in (1, 2):
        s = {"seed": seed, "sigma_kPa": 250.0, "axial_stress_Pa": 250e3, "unbreakable": unbreakable,
             "q0_MPa": None if unbreakable else 5.5, "particles": {"original_count": 100},
             "curves": {"shear_displacement_m": u.tolist(), "shear_stress_Pa": (slope * seed * u * 250e6).tolist(),
                        "height_change_m": (u / 10).tolist(), "crushed_originals": (u * 1e4).tolist(),
                        "crush_events_total": (u * 1e4 * (2 if cascade else 1)).tolist()}}
        runs.append(s)
    path.write_text(protocol.to_csv(protocol.curves(runs), protocol.CURVE_FIELDS))
    return path


def test_the_particle_count_is_drawn_only_where_fragments_crush(tmp_path):
    from figures import protocol_plot
    plain = protocol.read_curves(str(curves_csv(tmp_path / "a.csv", 0.1, False)))
    cascade = protocol.read_curves(str(curves_csv(tmp_path / "b.csv", 0.1, False, cascade=True)))
    assert not protocol_plot.fragments_crush(plain) and protocol_plot.fragments_crush(cascade)
    assert not protocol_plot.fragments_crush(protocol.read_curves(str(ROOT / "docs/protocol/study_scatter/a01b_curves.csv")))
    width = {}
    for tables, columns in (([plain, plain], 3), ([plain, cascade], 4)):
        png = tmp_path / f"p{columns}.png"
        protocol_plot.plot(tables, ["A", "B"], png)
        width[columns] = int.from_bytes(png.read_bytes()[16:20], "big")   # IHDR width [px]
    assert width[4] / width[3] == pytest.approx(4 / 3, rel=0.01)   # one more panel column


def run(*args):
    return subprocess.run([sys.executable, str(ROOT / "figures/protocol_plot.py"), *map(str, args)],
                          capture_output=True, text=True, cwd=ROOT)


def test_plot_writes_png_and_pdf(tmp_path):
    a, b = curves_csv(tmp_path / "a.csv", 0.1, False), curves_csv(tmp_path / "b.csv", 0.2, False)
    r = run(a, b, "--names", "slow", "fast", "-o", tmp_path / "out" / "fast_vs_slow.png")
    assert r.returncode == 0, r.stderr
    png = (tmp_path / "out" / "fast_vs_slow.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and (tmp_path / "out" / "fast_vs_slow.pdf").stat().st_size > 0


def test_tables_without_a_common_cell_or_not_curves_exit_2(tmp_path):
    a, b = curves_csv(tmp_path / "a.csv", 0.1, False), curves_csv(tmp_path / "b.csv", 0.1, True)
    r = run(a, b, "-o", tmp_path / "x.png")
    assert r.returncode == 2 and "share no group" in r.stderr and not (tmp_path / "x.png").exists()
    bad = tmp_path / "bad.csv"
    bad.write_text("group,sigma_kPa\nq5.50,250\n")
    r = run(bad, b, "-o", tmp_path / "y.png")
    assert r.returncode == 2 and str(bad) in r.stderr and "not a protocol curves table" in r.stderr


def test_a_series_of_tables_plots_in_one_figure_and_names_must_match(tmp_path):
    tables = [curves_csv(tmp_path / f"g{k}.csv", 0.1 * k, False) for k in (1, 2, 3)]
    r = run(*tables, "--names", "g1", "g2", "g3", "-o", tmp_path / "series_growth.png")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "series_growth.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    r = run(*tables, "--names", "g1", "g2", "-o", tmp_path / "bad.png")
    assert r.returncode == 2 and "3 tables and 2 names" in r.stderr and not (tmp_path / "bad.png").exists()
