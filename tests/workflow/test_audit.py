"""The audit (`bash scripts/run.sh audit RUN PROFILE`, workflow/scripts/audit_run.py) of one
smoke run against its committed reference data/reference/smoke/ (docs/reference_data.md):
the workflow's own rules prepare and shear it anew in a temporary folder, and its content
digest must be the reference's. One prepare and one shear of the 259-sphere smoke box
(18–24 s on one core), with the engine of the test command's build (CRUSHBOX_BUILD)."""
import json
import os
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import h5py
import numpy as np
import pytest

import refdata
from analysis import digest
from runs import Plan

REPO = Path(__file__).resolve().parents[2]
BUILD = REPO / os.environ.get("CRUSHBOX_BUILD", "build")
REF = REPO / "data" / "reference" / "smoke"
RUN = "unbreakable_s150"   # the cheapest: an unbreakable shear of 1 s on the smoke specimen at 150 kPa


def audit(*args, env=None):
    return subprocess.run([sys.executable, str(REPO / "workflow" / "scripts" / "audit_run.py"), *args],
                          cwd=REPO, capture_output=True, text=True, env=env)


def same_setup_as_reference(record: dict) -> bool:
    """This machine and build are the reference's: only then must the bytes be identical
    (across machines they are not measured; docs/reference_data.md)."""
    ref = record["run"]
    here, build = refdata.machine(), refdata.build_info(BUILD)
    rb = ref.get("build") or {}
    return (here == ref["cpu"] and build["native"] == rb.get("native")
            and build["cxx_compiler_version"] == rb.get("cxx_compiler_version"))


@pytest.fixture(scope="module")
def rerun(tmp_path_factory):
    if shutil.which("snakemake") is None:
        pytest.skip("snakemake is not installed")
    if not (BUILD / "engine" / "crushbox").is_file():
        pytest.skip(f"no engine in {BUILD} (the test command builds it first)")
    tmp = tmp_path_factory.mktemp("audit")
    p = audit(RUN, "--profile", "smoke", "--build-dir", str(BUILD), "--cores", "1", "--keep",
              env=dict(os.environ, TMPDIR=str(tmp)))
    kept = [d for d in tmp.iterdir() if d.name.startswith(f"crushbox-audit-smoke-{RUN}-")]
    return p, kept[0] if kept else None


def test_rerun_matches_the_committed_digest(rerun):
    p, _ = rerun
    assert p.returncode in (0, 1), p.stdout + p.stderr
    record, _ = digest.load_record(REF / "runs" / RUN / "digest.json")
    if same_setup_as_reference(record):
        assert p.returncode == 0, p.stdout + p.stderr
        assert "\nidentical (digest " + record["digest"] + ")" in p.stdout
    elif p.returncode != 0:
        warnings.warn(f"audit smoke/{RUN} on another machine or build than the reference's differs:\n{p.stdout}")


def test_a_changed_value_is_named(rerun, tmp_path):
    p, kept = rerun
    assert kept is not None, p.stdout + p.stderr
    result = kept / "results" / "smoke" / "runs" / f"{RUN}.h5"
    changed = tmp_path / "changed.h5"
    shutil.copyfile(result, changed)
    with h5py.File(changed, "a") as f:
        h = f["series/height"]
        h[5] = np.nextafter(h[5], np.inf)   # one unit in the last place of one value
    q = audit(RUN, "--profile", "smoke", "--result", str(changed))
    assert q.returncode == 1, q.stdout + q.stderr
    lines = q.stdout.splitlines()
    assert lines[1].startswith("differs: /series/height (dataset <f8 (101,)): content differs"), q.stdout
    # the rerun is the reference (this machine made both): then every other item is the same
    if p.returncode == 0:
        n = len(digest.load_record(REF / "runs" / RUN / "digest.json")[1])
        assert lines[2].startswith(f"  1 of {n} items differ")


def test_bad_names_exit_2_naming_what_exists():
    q = audit("nosuchrun", "--profile", "smoke", "--check")
    assert q.returncode == 2 and q.stdout == ""
    assert "run 'nosuchrun': not a reference run of profile smoke" in q.stderr and RUN in q.stderr
    q = audit(RUN, "--profile", "nosuchprofile", "--check")
    assert q.returncode == 2 and "profile 'nosuchprofile': no config/profiles/nosuchprofile.yaml" in q.stderr
    assert "smoke" in q.stderr


def test_reference_collection_is_complete_and_current():
    """Every simulation of the committed manifest has its summary and digest, no HDF5 file is
    committed, and every digest record was taken with the smoke profile's run configs of now."""
    manifest = json.loads((REF / "manifest.json").read_text())
    assert manifest["profile"] == "smoke"
    for name in ("claims.json", "claims.md"):
        assert (REF / name).is_file()
    assert not list((REPO / "data").rglob("*.h5"))
    plan = Plan(refdata.profile_config("smoke"))
    sims = {e["name"] for e in manifest["runs"] if e["alias_of"] is None}
    assert sims == {e["name"] for e in plan.simulations()}
    assert sims == {d.name for d in (REF / "runs").iterdir()}
    stale = []
    for name in sorted(sims):
        assert json.loads((REF / "runs" / name / "summary.json").read_text())["format"] == "crushbox.shear_summary"
        rec, _ = digest.load_record(REF / "runs" / name / "digest.json")
        run = rec["run"]
        assert run["name"] == name and run["profile"] == "smoke" and run["engine_commit"] and run["machine"]
        if run["config_digest"] != refdata.config_digest(plan.simulation(name)["config"]):
            stale.append(name)
    assert not stale, (f"the smoke profile's run configs changed since data/reference/smoke was collected "
                       f"({', '.join(stale)}): rerun the smoke workflow and `bash scripts/run.sh refdata smoke`")


def _results(root: Path, missing: str | None = None) -> Path:
    """A one-run results/<profile> folder in the workflow's layout (docs/workflow.md)."""
    res = root / "results" / "p"
    for d in ("runs", "summaries", "configs"):
        (res / d).mkdir(parents=True, exist_ok=True)
    entry = {"name": "r", "kind": "main", "seed": 1, "state": "s150", "alias_of": None,
             "result": "results/p/runs/r.h5", "summary": "results/p/summaries/r.json"}
    alias = dict(entry, name="rate_r_x1", kind="rate", alias_of="r")
    (res / "manifest.json").write_text(json.dumps({"profile": "p", "runs": [entry, alias]}))
    files = {"claims.json": "{}\n", "claims.md": "# claims\n",
             "summaries/r.json": '{"format": "crushbox.shear_summary"}\n',
             "configs/r.yaml": "seed: 1\n", "configs/s150.yaml": "seed: 1\n"}
    for name, text in files.items():
        if name != missing:
            (res / name).write_text(text)
    if missing != "runs/r.h5":
        with h5py.File(res / "runs" / "r.h5", "w") as f:
            f.attrs["crushbox_git_commit"] = np.bytes_("0123456789ab")
            f["series/height"] = np.linspace(0.024, 0.0238, 5)
            p = f.create_group("provenance")
            p.attrs.update(start_utc=np.bytes_("2026-12-25T10:00:00Z"), end_utc=np.bytes_("2026-12-25T10:01:40Z"),
                           threads=np.int64(2), crushbox_git_commit=np.bytes_("0123456789ab"))
    return res


def test_collect_reference_layout_and_atomic_replace(tmp_path, capsys):
    import collect_reference
    res, out = _results(tmp_path), tmp_path / "data" / "reference" / "p"
    assert collect_reference.main(["--results", str(res), "--out", str(out)]) == 0
    assert sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()) == \
        ["claims.json", "claims.md", "manifest.json", "runs/r/digest.json", "runs/r/summary.json"]
    rec, _ = digest.load_record(out / "runs" / "r" / "digest.json")
    assert rec["digest"] == digest.digest(res / "runs" / "r.h5")
    run = rec["run"]
    assert (run["engine_commit"], run["wall_time_s"], run["threads"], run["seed"]) == ("0123456789ab", 100.0, 2, 1)
    assert run["config_digest"] == refdata.config_digest({"seed": 1}) and run["build"] is None
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    # bad input: the file is named, exit status 2, and the previous collection stays as it was
    for missing in ("runs/r.h5", "summaries/r.json", "configs/s150.yaml"):
        res = _results(tmp_path / missing.replace("/", "_"), missing)
        assert collect_reference.main(["--results", str(res), "--out", str(out)]) == 2
        assert capsys.readouterr().err.strip().endswith(f"results/p/{missing}: missing")
        assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before
        assert sorted(p.name for p in out.parent.iterdir()) == ["p"]
