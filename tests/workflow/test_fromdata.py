"""`bash scripts/run.sh fromdata PROFILE` (workflow/scripts/fromdata.py): the claims, the figures
the summaries can draw and the index regenerated from the committed data/reference/<profile>/
alone (docs/reference_data.md, "Regenerating from the data"). Run in a copy of the code and
the smoke reference without results/ and build/, as a fresh clone has them: no HDF5 result and
no engine to fall back on. A few seconds: the claims and one figure."""
import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

import fromdata
import refdata

REPO = Path(__file__).resolve().parents[2]
REF = REPO / "data" / "reference" / "smoke"
CODE = ("analysis", "figures", "workflow", "config", "scripts")


@pytest.fixture(scope="module")
def clone(tmp_path_factory):
    """The code and the smoke reference as a fresh clone has them: no results/, no build/."""
    root = tmp_path_factory.mktemp("fromdata") / "repo"
    skip = shutil.ignore_patterns("__pycache__", "*.pyc", ".snakemake")
    for d in CODE:
        shutil.copytree(REPO / d, root / d, ignore=skip)
    shutil.copytree(REF, root / "data" / "reference" / "smoke", ignore=skip)
    return root


@pytest.fixture(scope="module")
def regenerated(clone):
    t0 = time.monotonic()
    p = subprocess.run(["bash", "scripts/run.sh", "fromdata", "smoke"], cwd=clone, capture_output=True, text=True)
    seconds = time.monotonic() - t0
    print(f"\nfromdata smoke: {seconds:.1f} s wall (bash scripts/run.sh fromdata smoke in a fresh copy)")
    return p, clone / "results" / "smoke-fromdata"


def fromdata_in(clone, *args):
    return subprocess.run([sys.executable, str(clone / "workflow" / "scripts" / "fromdata.py"), *args],
                          cwd=clone, capture_output=True, text=True)


def test_claims_are_the_committed_ones_byte_for_byte(regenerated):
    p, out = regenerated
    assert p.returncode == 0, p.stdout + p.stderr
    assert (out / "claims.md").read_bytes() == (REF / "claims.md").read_bytes(), (
        "claims.md regenerated from data/reference/smoke differs from the committed one: the analysis changed "
        "since the reference was collected (recollect it: docs/reference_data.md)")
    report = json.loads((out / "claims.json").read_text(encoding="utf-8"))
    assert len(report["claims"]) == 14
    assert "claims.md: byte for byte the committed one" in p.stdout


def test_the_manifest_points_at_the_committed_summaries(regenerated, clone):
    _, out = regenerated
    man = json.loads((out / "manifest.json").read_text(encoding="utf-8"))
    committed = json.loads((REF / "manifest.json").read_text(encoding="utf-8"))
    assert man["commit"] == committed["commit"] and len(man["runs"]) == len(committed["runs"])
    for e in man["runs"]:
        assert e["summary"] == f"data/reference/smoke/runs/{e.get('alias_of') or e['name']}/summary.json"
        assert (clone / e["summary"]).is_file()
    assert not (clone / "results" / "smoke").exists() and not (clone / "build").exists()


def test_index_draws_the_summary_figures_and_marks_the_hdf5_ones(regenerated):
    _, out = regenerated
    page = (out / "index.html").read_text(encoding="utf-8")
    names = fromdata.figure_names("smoke")
    draw, needs = fromdata.plan_figures(names, {"main", "validation", "rate", "scaling", "seed"})
    assert draw == ["fig11_envelopes"] and set(needs) == set(names) - {"fig11_envelopes"}
    for n in draw:
        assert (out / "figures" / f"{n}.png").is_file() and (out / "figures" / f"{n}.caption.md").is_file()
        assert f'src="figures/{n}.png"' in page
    for n in needs:
        assert not (out / "figures" / f"{n}.png").exists()
        section = page.split(f'<figure id="{n}">', 1)[1].split("</figure>", 1)[0]
        assert "needs the main job" in section and "missing" not in section
    assert "Regenerated from the committed reference data" in page
    assert not list(out.parent.glob(".smoke-fromdata.tmp-*"))      # the staging folder is gone


def test_every_profile_figure_is_classified():
    for profile in refdata.profiles():
        for n in fromdata.figure_names(profile):
            assert n in fromdata.SUMMARIES_ONLY or n in fromdata.NEEDS, f"{profile}: {n} not in fromdata.py's tables"


def test_a_profile_without_rate_runs_draws_their_not_run_figures(clone, tmp_path):
    # the default profile has no rate or scaling runs: those figures say "not run" from the manifest
    ref = tmp_path / "reference" / "smoke"
    shutil.copytree(REF, ref)
    man = json.loads((ref / "manifest.json").read_text(encoding="utf-8"))
    man["runs"] = [e for e in man["runs"] if e["kind"] not in ("rate", "scaling")]
    (ref / "manifest.json").write_text(json.dumps(man), encoding="utf-8")
    out = tmp_path / "out"
    p = fromdata_in(clone, "--profile", "smoke", "--reference", str(ref.parent), "--out", str(out))
    # the claims page's rate line changes with the runs removed: done, but not the committed claims
    assert p.returncode == 1, p.stdout + p.stderr
    assert "claims.md: DIFFERS" in p.stdout
    for n in ("fig11_envelopes", "rate_independence", "scaling_effect"):
        assert (out / "figures" / f"{n}.png").is_file(), n
    assert "not run" in (out / "figures" / "rate_independence.json").read_text(encoding="utf-8")


def test_unknown_profile_exits_2_naming_what_exists(clone):
    p = subprocess.run(["bash", "scripts/run.sh", "fromdata", "nosuch"], cwd=clone, capture_output=True, text=True)
    assert p.returncode == 2, p.stdout + p.stderr
    assert "profile nosuch: no reference data" in p.stderr and "collected: smoke" in p.stderr
    assert not (clone / "results" / "nosuch-fromdata").exists()


@pytest.mark.parametrize("break_it, named", [
    (lambda ref: (ref / "runs" / "q3.00_s150" / "summary.json").unlink(), "runs/q3.00_s150/summary.json: missing"),
    (lambda ref: (ref / "runs" / "q3.00_s150" / "summary.json").write_text("{", encoding="utf-8"),
     "runs/q3.00_s150/summary.json: not JSON"),
    (lambda ref: (ref / "manifest.json").write_text(json.dumps({"profile": "smoke", "runs": [{"name": "x"}]}),
                                                    encoding="utf-8"), "manifest.json: key commit"),
])
def test_bad_reference_exits_2_naming_the_file_and_writes_nothing(clone, tmp_path, break_it, named):
    ref = tmp_path / "reference" / "smoke"
    shutil.copytree(REF, ref)
    break_it(ref)
    out = tmp_path / "out"
    p = fromdata_in(clone, "--profile", "smoke", "--reference", str(ref.parent), "--out", str(out))
    assert p.returncode == 2, p.stdout + p.stderr
    assert named in p.stderr
    assert not out.exists()
