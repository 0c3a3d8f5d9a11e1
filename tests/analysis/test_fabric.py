"""analysis.fabric: roses and Fourier anisotropy on synthetic contact sets."""
from __future__ import annotations

import math

import numpy as np
import pytest

from analysis import fabric
from analysis.reader import Snapshot


def _unit(theta, plane="xz"):
    n = np.zeros((len(theta), 3))
    n[:, 0] = np.cos(theta)
    n[:, 2 if plane == "xz" else 1] = np.sin(theta)
    return n


def test_rose_sectors_centrosymmetry_and_mean():
    normals = _unit(np.radians([5.0, 5.0, 95.0]))
    centres, vals = fabric.rose(normals, np.array([1.0, 3.0, 10.0]), "xz")
    assert len(centres) == 36 and centres[0] == pytest.approx(math.radians(5))
    assert vals[0] == pytest.approx(2.0) and vals[18] == pytest.approx(2.0)      # θ and θ + π
    assert vals[9] == pytest.approx(10.0) and vals[27] == pytest.approx(10.0)
    assert np.isnan(vals[1])                                                    # empty sector
    assert len(fabric.rose(normals, np.ones(3), "xz", sector_deg=20.0)[0]) == 18


def test_rose_projection_planes_and_errors():
    n = np.array([[0.0, 1.0, 0.0]])                       # along y: no direction in x–z
    _, v = fabric.rose(n, [1.0], "xz")
    assert np.all(np.isnan(v))
    _, v = fabric.rose(n, [4.0], "xy")
    assert v[9] == pytest.approx(4.0) and v[27] == pytest.approx(4.0)
    with pytest.raises(ValueError):
        fabric.rose(n, [1.0], "zx")
    with pytest.raises(ValueError):
        fabric.rose(n, [1.0], "xz", sector_deg=7.0)


def test_fourier_recovers_known_anisotropy():
    t = (np.arange(36) + 0.5) * math.radians(10)
    f = 5.0 * (1 + 0.3 * np.cos(2 * (t - math.radians(75))))
    f0, a, th = fabric.fourier_anisotropy(t, f)
    assert f0 == pytest.approx(5.0) and a == pytest.approx(0.3) and math.degrees(th) == pytest.approx(75)
    f[3] = np.nan                                          # empty sectors are ignored
    assert fabric.fourier_anisotropy(t, f)[1] == pytest.approx(0.3)
    assert fabric.fourier_anisotropy(t, np.full(36, 2.0))[1] == pytest.approx(0, abs=1e-12)


def test_rose_then_fourier_on_many_contacts():
    rng = np.random.default_rng(3)
    th = rng.uniform(0, np.pi, 20000)
    n = _unit(th)
    force = 2.0 * (1 + 0.4 * np.cos(2 * (th - math.radians(100))))
    f0, a, tha = fabric.fourier_anisotropy(*fabric.rose(n, force, "xz"))
    assert f0 == pytest.approx(2.0, rel=0.01) and a == pytest.approx(0.4, abs=0.01)
    assert math.degrees(tha) == pytest.approx(100, abs=1.0)


def test_contact_forces_excludes_walls():
    c = {"normal": np.array([[1.0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]]),
         "fn": np.array([1.0, 2.0, 3.0]), "ft": np.array([[0, 3.0, 4.0], [0, 0, 0], [1.0, 0, 0]]),
         "wall": np.array([-1, 7, -1]), "id_j": np.array([5, -1, 9])}
    s = Snapshot(0.0, 0.0, 0, c, {})
    out = fabric.contact_forces(s)
    assert out["fn"].tolist() == [1.0, 3.0] and out["ft"].tolist() == [5.0, 1.0]
    assert len(fabric.contact_forces(s, include_walls=True)["fn"]) == 3
    assert len(fabric.contact_forces(Snapshot(0.0, 0.0, 0, {}, {}))["fn"]) == 0
