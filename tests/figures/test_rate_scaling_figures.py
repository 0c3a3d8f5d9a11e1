"""The rate and scaling figures (rate independence, inertial-mass scaling on/off) on synthetic
manifests: outputs exist and are byte-stable, the numbers are the summaries', the rate figure
reports analysis.rate's ensemble test ("too few seeds" with one seed a side, "no effect" and
"differs" on seed ensembles built for them), the scaling verdict against the seed scatter, and
a manifest without those runs gives a "not run in this profile" figure instead of failing.

Result files come from test_figures.write_result (docs/shear.md layout); the shear-stress,
lower-box and crush-count series are then replaced by curves whose peak and residual are set
here. Run: /usr/bin/python3 -m pytest tests/figures
"""
from __future__ import annotations

import hashlib
import json
import os
import runpy
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from test_figures import PY, REPO, write_result, write_summaries

sys.path.insert(0, str(REPO))
from analysis import metrics  # noqa: E402

SMOOTH_MM, RESIDUAL_FRACTION = 0.5, 0.1
V0 = 50.0


def set_curves(path: Path, peak: float, residual: float, lower: tuple[float, float] | None = None,
               crushed: int | None = None) -> None:
    """Replaces τ by σ·(residual·tanh(u/1 mm) + (peak − residual)·bump at 4 mm) (no noise);
    lower=(peak, residual) adds shear_stress_lower_box the same way; crushed sets the final
    value of crush_events[:, 0] (a linear ramp from 2 mm)."""
    with h5py.File(path, "r+") as f:
        s = f["series"]
        u = s["shear_displacement"][()]
        sig = float(f["servo"].attrs["target_axial_stress"])

        def shape(p, r):
            return sig * (r * np.tanh(u / 0.001) + (p - r) * np.exp(-((u - 0.004) / 0.002) ** 2))

        s["shear_stress_nominal"][...] = shape(peak, residual)
        if lower is not None:
            s["shear_stress_lower_box"] = shape(*lower)
        if crushed is not None:
            ev = s["crush_events"][()]
            ev[:, 0] = np.round(crushed * np.clip((u - 0.002) / (u[-1] - 0.002), 0, 1)).astype(np.int64)
            s["crush_events"][...] = ev


def expected_ratios(path: Path, column: str = "shear_stress_nominal") -> tuple[float, float]:
    """Peak and residual τ/σ as analysis.metrics gives them for the file's curve."""
    with h5py.File(path, "r") as f:
        u = f["series/shear_displacement"][()]
        tau = f[f"series/{column}"][()]
        sig = float(f["servo"].attrs["target_axial_stress"])
    return metrics.peak(u, tau, SMOOTH_MM * 1e-3)[0] / sig, metrics.residual(u, tau, RESIDUAL_FRACTION) / sig


def entry(name, kind, group, q0, sigma, seed, path, factor=1.0, scaling=None, alias_of=None):
    return {"name": name, "kind": kind, "group": group, "q0_MPa": q0, "sigma_kPa": sigma, "seed": seed,
            "shear_velocity_mm_s": V0 * factor, "velocity_factor": factor, "inertial_mass_scaling": scaling,
            "alias_of": alias_of, "state": f"s{sigma}", "result": str(path), "summary": None}


# Rate worlds: {group: {factor: (peak, residual)}} and whether files carry the lower-box column.
PASS_RATES = {"unbreakable": {0.5: (0.700 * 0.995, 0.550 * 1.010), 1.0: (0.700, 0.550), 2.0: (0.700 * 1.06, 0.550 * 1.08)},
              "q3.00": {0.5: (0.600 * 1.012, 0.450 * 0.990), 1.0: (0.600, 0.450), 2.0: (0.600 * 1.05, 0.450 * 1.04)}}
FAIL_RATES = {"unbreakable": {0.5: (0.700 * 0.95, 0.550 * 1.005), 1.0: (0.700, 0.550), 2.0: (0.700 * 1.1, 0.550 * 1.1)},
              "q3.00": {0.5: (0.600 * 1.005, 0.450 * 0.97), 1.0: (0.600, 0.450), 2.0: (0.600 * 1.05, 0.450 * 1.05)}}
Q0 = {"unbreakable": None, "q3.00": 3.0}


def build_world(root: Path, rates: dict | None, lower: bool, scaling: dict | None, seeds: dict | None) -> Path:
    """A manifest with main runs at 150 kPa, optional rate runs (x1 an alias of the main run, as
    workflow/scripts/runs.py writes it), optional scaling runs (on = alias of the main run) and
    seed runs of q3.00 at 150 kPa. scaling = {"on": (peak, crushed), "off": (peak, crushed)};
    seeds = {seed: (peak, crushed), or None for the main seed: an alias of the main run}."""
    runs_dir = root / "runs"
    runs_dir.mkdir(parents=True, exist_ok=True)
    runs = []
    main_curves = {"unbreakable": ((0.70, 0.55), 0), "q3.00": ((0.60, 0.45), 30)}
    if scaling:
        main_curves["q3.00"] = ((scaling["on"][0], 0.45), scaling["on"][1])
    for g, ((p, r), n) in main_curves.items():
        path = runs_dir / f"{g}_s150.h5"
        write_result(path, sigma_kpa=150, q0_mpa=Q0[g], seed=1, velocity_mm_s=V0)
        if rates:
            p, r = rates[g][1.0]
        set_curves(path, p, r, lower=(0.8 * p, 0.8 * r) if lower else None, crushed=n if Q0[g] else None)
        runs.append(entry(f"{g}_s150", "main", g, Q0[g], 150, 1, path))
    for g, by_factor in (rates or {}).items():
        for f, (p, r) in by_factor.items():
            name = f"rate_{g}_s150_x{f:g}"
            if f == 1.0:
                runs.append(entry(name, "rate", g, Q0[g], 150, 1, runs_dir / f"{g}_s150.h5", f, alias_of=f"{g}_s150"))
                continue
            path = runs_dir / f"{name}.h5"
            write_result(path, sigma_kpa=150, q0_mpa=Q0[g], seed=1, velocity_mm_s=V0 * f)
            # the lower box carries less and changes less with the rate than the upper box
            set_curves(path, p, r, lower=(0.8 * 0.700 if g == "unbreakable" else 0.8 * 0.600,
                                          0.8 * 0.550 if g == "unbreakable" else 0.8 * 0.450) if lower else None,
                       crushed=30 if Q0[g] else None)
            runs.append(entry(name, "rate", g, Q0[g], 150, 1, path, f))
    if scaling:
        main = runs_dir / "q3.00_s150.h5"
        runs.append(entry("scaling_q3.00_s150_on", "scaling", "q3.00", 3.0, 150, 1, main, scaling=True,
                          alias_of="q3.00_s150"))
        off = runs_dir / "scaling_q3.00_s150_off.h5"
        write_result(off, sigma_kpa=150, q0_mpa=3.0, seed=1, velocity_mm_s=V0)
        set_curves(off, scaling["off"][0], 0.45, crushed=scaling["off"][1])
        runs.append(entry("scaling_q3.00_s150_off", "scaling", "q3.00", 3.0, 150, 1, off, scaling=False))
    for sd, curves in (seeds or {}).items():
        name = f"seed{sd}_q3.00_s150"
        if curves is None:
            runs.append(entry(name, "seed", "q3.00", 3.0, 150, 1, runs_dir / "q3.00_s150.h5", scaling=True,
                              alias_of="q3.00_s150"))
            continue
        path = runs_dir / f"{name}.h5"
        write_result(path, sigma_kpa=150, q0_mpa=3.0, seed=sd, velocity_mm_s=V0)
        set_curves(path, curves[0], 0.45, crushed=curves[1])
        runs.append(entry(name, "seed", "q3.00", 3.0, 150, sd, path, scaling=True))
    write_summaries(runs)
    manifest = root / "manifest.json"
    manifest.write_text(json.dumps({"profile": "synthetic6", "commit": "6abc123", "description": "rate and scaling test",
                                    "claims": {"analysis": {"smooth_mm": SMOOTH_MM,
                                                            "residual_fraction": RESIDUAL_FRACTION}},
                                    "runs": runs}, indent=1))
    return manifest


SCRIPTS = ("rate_independence", "scaling_effect")
SCALING_PASS = {"on": (0.60, 30), "off": (0.61, 33)}
SCALING_FAIL = {"on": (0.60, 30), "off": (0.70, 33)}
SEEDS = {1: None, 2: (0.62, 36), 3: (0.585, 26)}   # seed 1 = the main run (scaling on)


def _sha(p: Path) -> str:
    return hashlib.sha256(p.read_bytes()).hexdigest()


def run_script(name: str, manifest: Path, out: Path, in_process: bool = False) -> None:
    if in_process:
        saved = sys.argv
        try:
            sys.argv = [name, "--manifest", str(manifest), "--out-dir", str(out)]
            runpy.run_path(str(REPO / "figures" / f"{name}.py"), run_name="__main__")
        finally:
            sys.argv = saved
        return
    p = subprocess.run([PY, str(REPO / "figures" / f"{name}.py"), "--manifest", str(manifest), "--out-dir", str(out)],
                       capture_output=True, text=True, env=dict(os.environ, PYTHONHASHSEED="random"), timeout=120)
    assert p.returncode == 0, f"{name} failed:\n{p.stderr}"


@pytest.fixture(scope="module")
def worlds(tmp_path_factory):
    """{world: (manifest, out dir)} with both scripts run on each."""
    specs = {
        "pass": dict(rates=PASS_RATES, lower=True, scaling=SCALING_PASS, seeds=SEEDS),
        "fail": dict(rates=FAIL_RATES, lower=False, scaling=SCALING_FAIL, seeds=SEEDS),
        "noseeds": dict(rates=None, lower=False, scaling=SCALING_PASS, seeds=None),
        "empty": dict(rates=None, lower=False, scaling=None, seeds=None),
    }
    out = {}
    for w, kw in specs.items():
        root = tmp_path_factory.mktemp(w)
        m = build_world(root, **kw)
        for s in SCRIPTS:
            run_script(s, m, root / "figures")
        out[w] = (m, root / "figures")
    return out


@pytest.mark.parametrize("world", ["pass", "empty"])
@pytest.mark.parametrize("name", SCRIPTS)
def test_outputs_exist_and_are_byte_stable(worlds, tmp_path, world, name):
    manifest, a = worlds[world]
    run_script(name, manifest, tmp_path, in_process=True)
    for ext in (".png", ".pdf", ".caption.md", ".json"):
        pa, pb = a / f"{name}{ext}", tmp_path / f"{name}{ext}"
        assert pa.is_file() and pa.stat().st_size > 0, pa
        assert _sha(pa) == _sha(pb), f"{name}{ext} differs between two runs"
    assert not [p for p in a.iterdir() if ".tmp-" in p.name]
    text = (a / f"{name}.caption.md").read_text()
    assert "synthetic6" in text and "6abc123" in text


def _rate_json(worlds, world):
    return json.loads((worlds[world][1] / "rate_independence.json").read_text())


def test_rate_numbers_are_the_metrics_of_the_curves(worlds):
    manifest, _ = worlds["pass"]
    runs = {r["name"]: r for r in json.loads(manifest.read_text())["runs"]}
    data = _rate_json(worlds, "pass")
    assert data["status"] == "run" and data["test"].startswith("analysis.rate") and "tolerance" not in data
    assert [(g["group"], g["sigma_kPa"]) for g in data["groups"]] == [("unbreakable", 150), ("q3.00", 150)]
    for g in data["groups"]:
        assert [r["factor"] for r in g["rates"]] == [0.5, 1.0, 2.0]
        ref = None
        for row in g["rates"]:
            path = Path(runs[row["run"]]["result"])
            for key, col in (("upper_box", "shear_stress_nominal"), ("lower_box", "shear_stress_lower_box")):
                p, r = expected_ratios(path, col)
                assert row[key]["peak"] == pytest.approx(p, rel=1e-12)
                assert row[key]["residual"] == pytest.approx(r, rel=1e-12)
            if row["factor"] == 1.0:
                ref = row["upper_box"]
                assert row["alias_of"] == f"{g['group']}_s150"
                assert row["upper_box"]["peak_change"] == 0.0
        half = g["rates"][0]["upper_box"]
        # descriptive changes against the default-rate run of the same seed
        assert half["peak_change"] == pytest.approx((half["peak"] - ref["peak"]) / ref["peak"], rel=1e-12)
        assert half["residual_change"] == pytest.approx((half["residual"] - ref["residual"]) / ref["residual"],
                                                        rel=1e-12)


@pytest.mark.parametrize("world", ["pass", "fail"])
def test_one_seed_a_side_is_too_few_seeds(worlds, world):
    """The rate runs of a profile have one seed: the ensemble test cannot decide, whatever the
    single runs' differences (5 % in the 'fail' world, < 1 % in the 'pass' one)."""
    data = _rate_json(worlds, world)
    for g in data["groups"]:
        assert g["verdict"]["verdict"] == "too few seeds" and g["verdict"]["seeds"] == [1, 1]
        assert {m["verdict"] for m in g["verdict"]["measures"]} == {"too few seeds"}
    text = (worlds[world][1] / "rate_independence.caption.md").read_text()
    for grp in ("unbreakable", "q3.00"):
        assert f"{grp} at 150 kPa: **too few seeds**" in text
    assert "±2 %" not in text and "**pass**" not in text     # no fixed tolerance, no single-run pass


def test_lower_box_reported_where_present_and_skipped_where_absent(worlds):
    for g in _rate_json(worlds, "pass")["groups"]:
        assert all(r["lower_box"] is not None for r in g["rates"])
    for g in _rate_json(worlds, "fail")["groups"]:
        assert all(r["lower_box"] is None for r in g["rates"])
    assert "dashed: shear_stress_lower_box" in (worlds["pass"][1] / "rate_independence.caption.md").read_text()
    assert "no shear_stress_lower_box" in (worlds["fail"][1] / "rate_independence.caption.md").read_text()


def build_rate_ensemble(root: Path, halved_shift: float) -> Path:
    """Rate runs of the unbreakable group at 150 kPa, seeds 1-3 at 1× and 0.5×: peak τ/σ
    0.70·(1 + jitter) at 1×, times (1 + halved_shift) at 0.5×, the same seed-to-seed jitter
    (−1, 0, +1 %) on both sides; the residual, height change and crushed count do not change."""
    runs = []
    for seed, jitter in ((1, -0.01), (2, 0.0), (3, 0.01)):
        for f in (1.0, 0.5):
            name = f"rate_unbreakable_s150_x{f:g}" + ("" if seed == 1 else f"_seed{seed}")
            path = root / "runs" / f"{name}.h5"
            path.parent.mkdir(parents=True, exist_ok=True)
            write_result(path, sigma_kpa=150, q0_mpa=None, seed=seed, velocity_mm_s=V0 * f, rows=40,
                         contacts_per_snapshot=50)
            peak = 0.70 * (1 + jitter) * (1 + (halved_shift if f == 0.5 else 0.0))
            set_curves(path, peak, 0.55)
            runs.append(entry(name, "rate", "unbreakable", None, 150, seed, path, f))
    write_summaries(runs)
    manifest = root / "manifest.json"
    manifest.write_text(json.dumps({"profile": "synthetic6", "commit": "6abc123", "runs": runs}))
    return manifest


@pytest.mark.parametrize("shift, expect", [(0.0, "no effect"), (0.05, "differs")])
def test_rate_figure_reports_the_ensemble_test(tmp_path, shift, expect):
    manifest = build_rate_ensemble(tmp_path, shift)
    run_script("rate_independence", manifest, tmp_path / "figures")
    data = json.loads((tmp_path / "figures" / "rate_independence.json").read_text())
    (g,) = data["groups"]
    assert g["verdict"]["verdict"] == expect and g["verdict"]["seeds"] == [3, 3]
    peak = next(m for m in g["verdict"]["measures"] if m["measure"] == "peak_ratio")
    assert peak["verdict"] == expect and peak["n_a"] == peak["n_b"] == 3
    assert [r["seed"] for r in g["rates"]] == [1, 2, 3, 1, 2, 3]     # 0.5× first, then 1×
    text = (tmp_path / "figures" / "rate_independence.caption.md").read_text()
    assert f"unbreakable at 150 kPa: **{expect}**" in text


def _scaling_json(worlds, world):
    return json.loads((worlds[world][1] / "scaling_effect.json").read_text())


@pytest.mark.parametrize("world, verdict", [("pass", "pass"), ("fail", "fail"), ("noseeds", "not evaluable")])
def test_scaling_verdict_against_seed_scatter(worlds, world, verdict):
    data = _scaling_json(worlds, world)
    assert data["status"] == "run" and len(data["cases"]) == 1
    c = data["cases"][0]
    assert (c["group"], c["sigma_kPa"]) == ("q3.00", 150)
    assert c["on"]["run"] == "scaling_q3.00_s150_on" and c["on"]["alias_of"] == "q3.00_s150"
    spec = SCALING_FAIL if world == "fail" else SCALING_PASS
    assert c["on"]["crushed"] == spec["on"][1] and c["off"]["crushed"] == spec["off"][1]
    cm = c["comparison"]
    assert cm["differences"]["crushed"] == spec["off"][1] - spec["on"][1]
    assert cm["differences"]["peak"] == pytest.approx(c["off"]["peak"] - c["on"]["peak"], rel=1e-12)
    assert cm["verdict"] == verdict
    text = (worlds[world][1] / "scaling_effect.caption.md").read_text()
    assert f"q3.00 at 150 kPa: **{verdict}**" in text
    if world == "noseeds":
        assert c["seeds"] == [] and cm["scatter"] == {}
        return
    # three distinct simulations: the main run (seed 1, via its alias) and seeds 2, 3
    assert [s["seed"] for s in c["seeds"]] == [1, 2, 3]
    peaks = [s["peak"] for s in c["seeds"]]
    assert cm["scatter"]["peak"]["range"] == pytest.approx(max(peaks) - min(peaks), rel=1e-12)
    assert cm["scatter"]["crushed"]["range"] == 36 - 26
    assert cm["verdicts"]["crushed"] == "pass"                       # 3 < 10
    assert cm["verdicts"]["peak"] == ("pass" if world == "pass" else "fail")
    for r in ("seed2_q3.00_s150", "seed3_q3.00_s150", "scaling_q3.00_s150_off"):
        assert f"| {r} |" in text


def test_not_run_in_this_profile(worlds):
    _, out = worlds["empty"]
    for name in SCRIPTS:
        data = json.loads((out / f"{name}.json").read_text())
        assert data["status"] == "not run"
        assert "not run in this profile" in (out / f"{name}.caption.md").read_text()


@pytest.mark.parametrize("overlay", ["smoke", "default"])
def test_manifest_of_the_run_plan(tmp_path, overlay):
    """The entries workflow/scripts/runs.py writes for a real profile (aliases, factors, the
    scaling flag), with synthetic result files at their paths: both scripts run, and the default
    profile (no scaling runs, rate runs of the unbreakable group only) says so."""
    import yaml
    sys.path.insert(0, str(REPO / "workflow" / "scripts"))
    from runs import Plan, deep_merge
    cfg = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    cfg = deep_merge(cfg, yaml.safe_load((REPO / "config" / "profiles" / f"{overlay}.yaml").read_text()))
    entries = [e for e in Plan(cfg).manifest_runs() if e["kind"] in ("main", "rate", "scaling", "seed")
               and e["sigma_kPa"] == 150]
    prefix = f"results/{cfg['profile']}/"
    written = set()
    for e in entries:
        e["result"] = str(tmp_path / e["result"][len(prefix):])
        if e["result"] in written:
            continue
        written.add(e["result"])
        Path(e["result"]).parent.mkdir(parents=True, exist_ok=True)
        write_result(Path(e["result"]), sigma_kpa=150, q0_mpa=e["q0_MPa"], seed=e["seed"],
                     velocity_mm_s=e["shear_velocity_mm_s"], rows=30, contacts_per_snapshot=50)
    write_summaries(entries)
    manifest = tmp_path / "manifest.json"
    manifest.write_text(json.dumps({"profile": cfg["profile"], "commit": "x", "runs": entries}))
    for s in SCRIPTS:
        run_script(s, manifest, tmp_path / "figures")
    rate = json.loads((tmp_path / "figures" / "rate_independence.json").read_text())
    scaling = json.loads((tmp_path / "figures" / "scaling_effect.json").read_text())
    groups = [g["group"] for g in rate["groups"]]
    # the default profile runs no rate test of its own (its rate.evidence names the study's)
    assert groups == (["unbreakable", "q3.00"] if overlay == "smoke" else [])
    for g in rate["groups"]:
        assert [r["factor"] for r in g["rates"]] == sorted(cfg["rate"]["factors"])  # every factor of the plan
        # the profiles shear their rate runs from one seed: the ensemble test cannot decide
        assert g["verdict"]["verdict"] == "too few seeds"
    if overlay == "smoke":
        (c,) = scaling["cases"]
        assert c["on"]["alias_of"] == "q3.00_s150" and [s["seed"] for s in c["seeds"]] == [1, 2]
        assert c["comparison"]["verdict"] in ("pass", "fail")
    else:
        assert scaling["status"] == "not run"
        assert "not run in this profile" in (tmp_path / "figures" / "scaling_effect.caption.md").read_text()
