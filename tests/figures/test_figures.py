"""Every figure script on a small synthetic profile: outputs exist, are non-empty, are
byte-identical across two runs, and each caption lists its runs; the VTK export is
well-formed. The synthetic results are written with h5py in the layout of docs/shear.md
(with /crush_events as docs/pipeline.md adds it), so the scripts read them through
analysis.reader like real engine output.

Run: /usr/bin/python3 -m pytest tests/figures
"""
from __future__ import annotations

import hashlib
import json
import os
import runpy
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import h5py
import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
PY = "/usr/bin/python3"

BOX_W, BOX_H = 0.088, 0.056
D0 = 0.005
SIZE_FACTOR = 4.0 ** (-1.0 / 3.0)   # child radius / parent radius, grown
SIGMAS = (150, 200)
GROUPS = {"unbreakable": None, "q3.00": 3.0, "q5.50": 5.5}
SNAP_MM = (0.0, 8.8, 17.6)

# (script, needs --fragments)
SCRIPTS = [
    ("fig04_psd", False), ("fig05_validation", False), ("fig06_fragments", True),
    ("fig07_crushed_3d", False), ("fig08_crushed_section", False), ("fig09_size_classes", False),
    ("fig10_shear_stress", False), ("fig11_envelopes", False), ("fig12_height_change", False),
    ("fig13_rose_vertical", False), ("fig14_rose_horizontal", False),
]


# ------------------------------------------------------------------ synthetic results
def _tetrahedron(rng) -> np.ndarray:
    v = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], float) / np.sqrt(3.0)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return v @ q.T


def _grid_specimen(n_side: tuple[int, int, int], width: float, height: float, r: float, rng):
    nx, ny, nz = n_side
    gx = (np.arange(nx) + 0.5) / nx * width - width / 2
    gy = (np.arange(ny) + 0.5) / ny * width - width / 2
    gz = (np.arange(nz) + 0.5) / nz * height
    x = np.array(np.meshgrid(gx, gy, gz, indexing="ij")).reshape(3, -1).T
    x += rng.uniform(-0.1, 0.1, x.shape) * r
    return x, np.full(len(x), r)


def crush(x, r, crush_prob, rng, max_generation=3):
    """Replaces particles by 4 grown children with probability crush_prob(x, generation);
    returns the final particles and the crush events (the engine's bookkeeping, simplified)."""
    ids = list(range(len(x)))
    parts = {i: dict(x=x[i], r=r[i], gen=0, parent=-1) for i in ids}
    next_id = len(x)
    events = []
    queue = list(ids)
    while queue:
        i = queue.pop(0)
        p = parts[i]
        if p["gen"] >= max_generation or rng.uniform() >= crush_prob(p["x"], p["gen"]):
            continue
        kids = []
        for off in _tetrahedron(rng):
            parts[next_id] = dict(x=p["x"] + off * 0.55051 * p["r"], r=p["r"] * SIZE_FACTOR,
                                  gen=p["gen"] + 1, parent=i)
            kids.append(next_id)
            queue.append(next_id)
            next_id += 1
        events.append((i, kids, p["x"], 2 * p["r"], p["gen"]))
        del parts[i]
    keys = sorted(parts)
    final = {
        "id": np.array(keys, np.int64),
        "x": np.array([parts[k]["x"] for k in keys]),
        "r": np.array([parts[k]["r"] for k in keys]),
        "generation": np.array([parts[k]["gen"] for k in keys], np.int32),
        "parent": np.array([parts[k]["parent"] for k in keys], np.int64),
    }
    return final, events


def _contacts(rng, ids, anisotropy: float, n: int, theta_a: float = np.pi / 4):
    """Pair contacts with normals concentrated around theta_a in the x-z plane, plus 5 wall contacts."""
    a = rng.choice(ids, size=(n, 2))
    a = a[a[:, 0] != a[:, 1]]
    a.sort(axis=1)
    a = np.unique(a, axis=0)
    m = len(a)
    th = rng.uniform(0, 2 * np.pi, m)
    keep = rng.uniform(size=m) < (1 + anisotropy * np.cos(2 * (th - theta_a))) / (1 + anisotropy)
    a, th = a[keep], th[keep]
    m = len(a)
    phi = rng.normal(0, 0.6, m)
    normal = np.stack([np.cos(th) * np.cos(phi), np.sin(phi), np.sin(th) * np.cos(phi)], axis=1)
    fn = 10.0 * (1 + anisotropy * np.cos(2 * (th - theta_a))) * rng.uniform(0.5, 1.5, m)
    t = np.cross(normal, [0.0, 1.0, 0.0])
    ft = t * (0.3 * fn)[:, None]
    w = 5
    return {
        "id_i": np.concatenate([a[:, 0], ids[:w]]).astype(np.int64),
        "id_j": np.concatenate([a[:, 1], -np.ones(w)]).astype(np.int64),
        "wall": np.concatenate([-np.ones(m), np.arange(w)]).astype(np.int32),
        "point": rng.uniform(-0.04, 0.04, (m + w, 3)),
        "normal": np.concatenate([normal, np.tile([0.0, 0.0, -1.0], (w, 1))]),
        "ft": np.concatenate([ft, np.zeros((w, 3))]),
        "moment": np.zeros((m + w, 3)),
        "fn": np.concatenate([fn, np.full(w, 5.0)]),
        "overlap": np.full(m + w, 1e-6),
    }


def write_result(path: Path, *, sigma_kpa: float, q0_mpa: float | None, seed: int,
                 gradation: bool = False, base=None, rows: int = 60, velocity_mm_s: float = 50.0,
                 contacts_per_snapshot: int = 400) -> None:
    """A small result file in the layout of docs/shear.md. base=(x, r) replaces the grid specimen."""
    rng = np.random.default_rng(seed * 1000 + int(sigma_kpa) + int(10 * (q0_mpa or 0)))
    width, height = (0.5, 0.3) if gradation else (BOX_W, BOX_H)
    if base is None:
        x0, r0 = _grid_specimen((6, 6, 4), width, height, D0 / 2 if not gradation else 0.01, rng)
    else:
        x0, r0 = base
    ids0 = np.arange(len(x0), dtype=np.int64)
    # crushing: more for weaker particles, higher stress, near the shear plane and the diagonals
    if q0_mpa is None:
        prob = lambda x, g: 0.0  # noqa: E731
    else:
        k = (sigma_kpa / 150.0) * (3.0 / q0_mpa) ** 3.3

        def prob(x, g):
            plane = np.exp(-((x[2] - height / 2) / 0.008) ** 2)
            diag = np.exp(-(((x[2] - height / 2) - (x[0] * height / width)) / 0.006) ** 2)
            return min(0.95, k * (0.15 + 0.5 * plane + 0.4 * diag) * 0.5 ** g)
    final, events = crush(x0, r0, prob, rng)
    u = np.linspace(0.0, 0.0176, rows)
    sig = sigma_kpa * 1e3
    weak = 0.0 if q0_mpa is None else (3.0 / q0_mpa)
    tau = sig * (0.75 - 0.15 * weak) * np.tanh(u / 0.0015) * (1 - 0.15 * np.clip(u / 0.0176, 0, 1))
    tau += rng.normal(0, 0.01 * sig, rows)
    dh = -0.0002 * (1 + 2 * weak) * (sigma_kpa / 150) * u / 0.0176 * 10
    n_ev = len(events)
    ev_gen = np.array([e[4] for e in events], np.int64)
    ev_u = np.sort(rng.uniform(0.002, 0.0176, n_ev))
    cum = np.zeros((rows, 4), np.int64)
    for g in range(4):
        cum[:, g] = np.searchsorted(np.sort(ev_u[ev_gen == g]), u, side="right")
    config = {"seed": seed, "axial_stress_kPa": float(sigma_kpa),
              "box": {"width_mm": width * 1e3, "height_mm": height * 1e3},
              "shear": {"velocity_mm_s": velocity_mm_s, "displacement_mm": 17.6},
              "crushing": ({"unbreakable": True} if q0_mpa is None
                           else {"unbreakable": False, "q0_MPa": q0_mpa})}
    with h5py.File(path, "w") as f:
        f.attrs.update({"format": "crushbox.shear_result", "format_version": 1, "crushbox_version": "0.0-test",
                        "crushbox_git_commit": "synthetic", "units": "SI: m, kg, s, N, N*m, Pa",
                        "config": json.dumps(config, sort_keys=True), "seed": seed, "dt": 7.5e-8,
                        "box_width": width, "box_height": height})
        c = f.create_group("consolidation")
        c.attrs.update({"steps": 1000, "time": 0.1, "porosity": 0.455, "coordination": 4.0,
                        "unbalanced_force_ratio": 1e-5, "axial_stress": sig, "height": height,
                        "particles": len(x0), "target_porosity": 0.455, "loose_height": 2 * height})
        if gradation:
            g = f.create_group("gradation")
            size = np.array([10, 12.5, 16, 20, 25, 31.5, 40, 45]) * 1e-3
            target = np.array([0, 12, 25, 38, 52, 70, 90, 100]) / 100
            g["size"], g["target_passing"] = size, target
            g["generated_passing"] = np.clip(target + rng.normal(0, 0.01, len(size)), 0, 1)
        sv = f.create_group("servo")
        sv.attrs.update({"target_axial_stress": sig, "mean_deviation": 0.0, "mean_abs_deviation": 0.004,
                         "max_abs_deviation": 0.05, "steps": 1000})
        s = f.create_group("series")
        cols = {"step": np.arange(rows, dtype=np.int64) * 100, "time": u / (velocity_mm_s * 1e-3),
                "stage": np.full(rows, 3, np.int32), "shear_displacement": u,
                "shear_stress_nominal": tau, "shear_stress_corrected": tau * 1.05,
                "axial_stress": np.full(rows, sig), "height": height + dh, "height_change": dh,
                "porosity": np.full(rows, 0.45), "particle_count": len(x0) + 3 * cum.sum(1),
                "kinetic_energy": np.full(rows, 1e-4), "unbalanced_force_ratio": np.full(rows, 1e-3),
                "coordination": np.full(rows, 4.5),
                "inertial_number": np.full(rows, 5.9e-4 * np.sqrt(150 / sigma_kpa) * velocity_mm_s / 50),
                "platen_contacts": np.full(rows, 60, np.int64), "outside": np.zeros(rows, np.int64),
                "crush_events": cum}
        for k, v in cols.items():
            s[k] = v
        snaps = f.create_group("snapshots")
        initial = {"id": ids0, "x": x0, "r": r0, "generation": np.zeros(len(x0), np.int32),
                   "parent": -np.ones(len(x0), np.int64)}
        for i, mm in enumerate(SNAP_MM):
            g = snaps.create_group(f"{i:03d}")
            g.attrs.update({"target_displacement": mm * 1e-3, "step": i * 1000, "shear_displacement": mm * 1e-3})
            parts = initial if i == 0 else final
            ids = parts["id"]
            aniso = 0.5 * (1 - 0.4 * i * (0.5 + weak))
            for k, v in _contacts(rng, ids, aniso, contacts_per_snapshot).items():
                g[f"contacts/{k}"] = v
            for k, v in parts.items():
                g[f"particles/{k}"] = v
        fin = f.create_group("final")
        fin.attrs.update({"step": 3000, "shear_displacement": 0.0176})
        for k, v in final.items():
            fin[f"particles/{k}"] = v
        ce = f.create_group("crush_events")
        ce["step"] = (ev_u / 0.0176 * 3000).astype(np.int64)
        ce["shear_displacement"] = ev_u
        ce["parent_id"] = np.array([e[0] for e in events], np.int64)
        ce["child_ids"] = np.array([e[1] for e in events], np.int64).reshape(-1, 4)
        ce["position"] = np.array([e[2] for e in events], float).reshape(-1, 3)
        ce["diameter"] = np.array([e[3] for e in events], float)
        ce["q"] = np.full(n_ev, 5e6)
        ce["q_lim"] = np.full(n_ev, 4.9e6)
        ce["generation"] = ev_gen.astype(np.int32)
        ce["growth_work"] = np.full(n_ev, 1e-7)
        ce["kinetic_energy_injected"] = np.full(n_ev, 1e-8)
        ce["max_overlap_ratio"] = np.full(n_ev, 0.01)


def write_fragments(path: Path) -> None:
    """A hand-written stand-in for `crushbox fragments --diameter-mm 5 --seed 1 --parent-id 0`."""
    R = 0.0025
    v = _tetrahedron(np.random.default_rng(1))
    children = [{"x": list(c * 0.55051 * R), "r_birth": 0.44949 * R, "r_final": R * SIZE_FACTOR} for c in v]
    path.write_text(json.dumps({"parent": {"x": [0.0, 0.0, 0.0], "r": R}, "children": children}))


def write_summaries(runs: list[dict]) -> None:
    """Each entry's summary as the workflow's `summarise` rule writes it (analysis.summarise with
    config/claims.yaml's parameters, one per result file), beside the result; sets its path."""
    sys.path.insert(0, str(REPO))
    from analysis import summarise
    from analysis.atomic import write_json_atomic
    from analysis.config import load_config
    from analysis.reader import load_result
    params = load_config()["analysis"]
    done: dict[str, str] = {}
    for e in runs:
        if e["result"] not in done:
            path = Path(e["result"]).with_suffix(".summary.json")
            write_json_atomic(summarise.summarise(load_result(e["result"]), params), path)
            done[e["result"]] = str(path)
        e["summary"] = done[e["result"]]


def build_profile(root: Path, relative: bool = False) -> Path:
    """Writes a synthetic profile (main, seed, validation runs) and its manifest; returns the manifest."""
    runs_dir = root / "runs"
    runs_dir.mkdir(parents=True, exist_ok=True)
    runs = []

    def add(name, kind, group, q0, sigma, seed, **kw):
        p = runs_dir / f"{name}.h5"
        write_result(p, sigma_kpa=sigma, q0_mpa=q0, seed=seed, **kw)
        runs.append({"name": name, "kind": kind, "group": group, "q0_MPa": q0, "sigma_kPa": sigma,
                     "seed": seed, "shear_velocity_mm_s": 50.0, "result": str(p), "summary": None})

    for group, q0 in GROUPS.items():
        for s in SIGMAS:
            add(f"{group}_s{s}", "main", group, q0, s, 1)
    add("q5.50_s150_seed2", "seed", "q5.50", 5.5, 150, 2)
    for s in (100, 200, 300):
        add(f"validation_s{s}", "validation", "unbreakable", None, s, 1, gradation=True)
    write_summaries(runs)
    manifest = root / "manifest.json"
    manifest.write_text(json.dumps({"profile": "synthetic", "commit": "0123abc", "description": "test",
                                    "claims": {"analysis": {"smooth_mm": 0.5}}, "runs": runs}, indent=1))
    return manifest


# ------------------------------------------------------------------ tests
def _sha(p: Path) -> str:
    return hashlib.sha256(p.read_bytes()).hexdigest()


@pytest.fixture(scope="module")
def profile(tmp_path_factory):
    root = tmp_path_factory.mktemp("profile")
    manifest = build_profile(root)
    frag = root / "fragments.json"
    write_fragments(frag)
    return root, manifest, frag


def _run_all(manifest: Path, frag: Path, out: Path) -> None:
    env = dict(os.environ, PYTHONHASHSEED="random")
    procs = []
    for name, needs_frag in SCRIPTS:
        cmd = [PY, str(REPO / "figures" / f"{name}.py"), "--manifest", str(manifest), "--out-dir", str(out)]
        if needs_frag:
            cmd += ["--fragments", str(frag)]
        procs.append((name, subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)))
    for name, p in procs:
        out_, err = p.communicate(timeout=120)
        assert p.returncode == 0, f"{name} failed:\n{err.decode()}"


def _run_all_in_process(manifest: Path, frag: Path, out: Path) -> None:
    """The same scripts again, in this process (another hash seed, matplotlib already warm):
    the second run of the byte-stability check, at a fraction of the cost of 11 processes."""
    saved = sys.argv
    try:
        for name, needs_frag in SCRIPTS:
            sys.argv = [name, "--manifest", str(manifest), "--out-dir", str(out)]
            if needs_frag:
                sys.argv += ["--fragments", str(frag)]
            runpy.run_path(str(REPO / "figures" / f"{name}.py"), run_name="__main__")
    finally:
        sys.argv = saved


@pytest.fixture(scope="module")
def outputs(profile, tmp_path_factory):
    root, manifest, frag = profile
    a, b = tmp_path_factory.mktemp("out_a"), tmp_path_factory.mktemp("out_b")
    _run_all(manifest, frag, a)
    _run_all_in_process(manifest, frag, b)
    return a, b


@pytest.mark.parametrize("name", [s for s, _ in SCRIPTS])
def test_outputs_exist_and_are_byte_stable(outputs, name):
    a, b = outputs
    for ext in (".png", ".pdf", ".caption.md"):
        pa, pb = a / f"{name}{ext}", b / f"{name}{ext}"
        assert pa.is_file() and pa.stat().st_size > 0, pa
        assert _sha(pa) == _sha(pb), f"{name}{ext} differs between two runs"
    assert not [p for p in a.iterdir() if ".tmp-" in p.name], "temporary files left behind"


@pytest.mark.parametrize("name", [s for s, _ in SCRIPTS])
def test_caption_lists_runs_profile_and_commit(outputs, profile, name):
    root, manifest, _ = profile
    text = (outputs[0] / f"{name}.caption.md").read_text()
    assert "synthetic" in text and "0123abc" in text
    runs = json.loads(manifest.read_text())["runs"]
    expect = {
        "fig04_psd": [r for r in runs if r["kind"] == "validation"],
        "fig05_validation": [r for r in runs if r["kind"] == "validation"],
        "fig06_fragments": [],
        "fig07_crushed_3d": [r for r in runs if r["kind"] == "main" and r["group"] == "q5.50"],
        "fig08_crushed_section": [r for r in runs if r["kind"] == "main" and r["group"] == "q5.50"],
        "fig13_rose_vertical": [r for r in runs if r["kind"] == "main" and r["sigma_kPa"] == max(SIGMAS)],
        "fig14_rose_horizontal": [r for r in runs if r["kind"] == "main" and r["sigma_kPa"] == max(SIGMAS)],
    }.get(name, [r for r in runs if r["kind"] == "main"])
    for r in expect:
        assert f"| {r['name']} |" in text, f"{name}: run {r['name']} not in the caption"
        assert r["result"] in text
    if name in ("fig10_shear_stress", "fig12_height_change"):
        assert "| q5.50_s150_seed2 |" in text      # the seed band's runs are listed too
    if name == "fig06_fragments":
        assert "fragments.json" in text
    else:
        assert "inertial number" in text


def test_relative_result_paths_resolve_against_the_repository(profile, tmp_path):
    """Manifest paths are relative to the repository root (docs/pipeline.md)."""
    sys.path.insert(0, str(REPO))
    from analysis.manifest import load_manifest, resolve
    root, manifest, _ = profile
    m = load_manifest(manifest)
    rel = os.path.relpath(m.runs[0].path, REPO)
    assert resolve(rel) == m.runs[0].path.resolve() or resolve(rel).samefile(m.runs[0].path)


def test_missing_runs_fail_clearly(tmp_path):
    manifest = tmp_path / "m.json"
    manifest.write_text(json.dumps({"profile": "empty", "commit": "x", "runs": []}))
    p = subprocess.run([PY, str(REPO / "figures" / "fig10_shear_stress.py"), "--manifest", str(manifest),
                        "--out-dir", str(tmp_path / "o")], capture_output=True, text=True)
    assert p.returncode != 0 and "no main runs" in p.stderr


def test_vtk_export_is_well_formed(profile, tmp_path):
    root, manifest, _ = profile
    result = root / "runs" / "q3.00_s200.h5"
    p = subprocess.run([PY, "-m", "analysis.vtk", str(result), "--out-dir", str(tmp_path)],
                       cwd=REPO, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    files = sorted(tmp_path.glob("*.vtp"))
    assert [f.name for f in files] == ["q3.00_s200_final.vtp", "q3.00_s200_snapshot000.vtp",
                                       "q3.00_s200_snapshot001.vtp", "q3.00_s200_snapshot002.vtp"]
    with h5py.File(result, "r") as f:
        n_final = len(f["final/particles/id"])
        n0 = len(f["snapshots/000/particles/id"])
    for fpath, n in ((files[0], n_final), (files[1], n0)):
        root_el = ET.parse(fpath).getroot()
        assert root_el.tag == "VTKFile" and root_el.get("type") == "PolyData"
        piece = root_el.find("PolyData/Piece")
        assert int(piece.get("NumberOfPoints")) == n and int(piece.get("NumberOfVerts")) == n
        pts = np.array(piece.find("Points/DataArray").text.split(), float)
        assert pts.size == 3 * n
        names = {d.get("Name"): d for d in piece.find("PointData")}
        assert {"radius", "id", "generation", "parent"} <= set(names)
        assert len(names["radius"].text.split()) == n
        gens = np.array(names["generation"].text.split(), int)
        assert gens.min() >= 0
    assert n_final > n0       # this run crushed: the final state has more particles
