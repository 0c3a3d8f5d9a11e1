"""A profile accumulated across sessions (docs/reference_data.md, "Accumulating a profile across
sessions"): `collect_reference.py --partial` merges the plan's finished runs into the committed
collection, refuses a run whose digest differs and runs of another engine, writes status.json
and, once complete, the manifest from the plan and the committed summaries (make_manifest.py
manifest_from_data) with its claims; `accumulate.py targets` names the missing runs for
`bash scripts/run.sh missing`. On copies of data/reference/smoke/ in temporary folders, with
small HDF5 files written here standing in for results: no engine run."""
import json
import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
import yaml

import accumulate
import collect_reference
import make_manifest
import refdata
from analysis import digest
from runs import Plan

REPO = Path(__file__).resolve().parents[2]
REF = REPO / "data" / "reference" / "smoke"
SCRIPTS = REPO / "workflow" / "scripts"
# the engine commit of data/reference/smoke's runs, read from the reference itself
ENGINE = json.loads((REF / "runs" / "unbreakable_s150" / "digest.json").read_text())["run"]["engine_commit"]
DROPPED = ["q3.00_s150", "unbreakable_s300", "validation_s100"]


@pytest.fixture(scope="module")
def plan():
    return Plan(refdata.profile_config("smoke"))


def reference_copy(root: Path, drop=(), top=True) -> Path:
    """data/reference/smoke copied to root/ref/smoke without the runs `drop` (and without the
    manifest and claims unless `top`)."""
    out = root / "ref" / "smoke"
    shutil.copytree(REF, out)
    for name in drop:
        shutil.rmtree(out / "runs" / name)
    if not top:
        for name in ("manifest.json", "claims.json", "claims.md"):
            (out / name).unlink()
    return out


def results(root: Path, plan: Plan, names, engine=ENGINE, bump=0.0) -> Path:
    """root/results/smoke in the workflow's layout with a small stand-in result per run (its
    digest is not the committed one), the committed summary and the plan's run configs."""
    res = root / "results" / "smoke"
    for d in ("runs", "summaries", "configs"):
        (res / d).mkdir(parents=True, exist_ok=True)
    for name in names:
        e = plan.simulation(name)
        for n in (name, e["state"]):   # as make_run_config.py writes them
            (res / "configs" / f"{n}.yaml").write_text(
                yaml.safe_dump(plan.run_config(n), sort_keys=False, default_flow_style=None, width=100))
        with h5py.File(res / "runs" / f"{name}.h5", "w") as f:
            f.attrs["crushbox_git_commit"] = np.bytes_(engine)
            f["series/height"] = np.linspace(0.024, 0.0238, 5) + bump + len(name) * 1e-6
            p = f.create_group("provenance")
            p.attrs.update(start_utc=np.bytes_("2026-12-25T10:00:00Z"), end_utc=np.bytes_("2026-12-25T10:01:40Z"),
                           threads=np.int64(1), crushbox_git_commit=np.bytes_(engine))
        # written after the result, as the workflow's summarise does
        shutil.copyfile(REF / "runs" / name / "summary.json", res / "summaries" / f"{name}.json")
    return res


def collect(res: Path, out: Path, *extra):
    return collect_reference.main(["--partial", "--results", str(res), "--out", str(out), *extra])


def files(d: Path) -> dict:
    return {p.relative_to(d).as_posix(): p.read_bytes() for p in d.rglob("*") if p.is_file()}


def test_status_lists_the_missing_runs(tmp_path, plan, capsys):
    out = reference_copy(tmp_path, DROPPED, top=False)
    before = files(out)
    assert collect(tmp_path / "results" / "smoke", out) == 0   # no results: only status.json is written
    after = files(out)
    assert set(after) - set(before) == {"status.json"} and all(after[k] == v for k, v in before.items())
    st = json.loads(after["status.json"])
    sims = [e["name"] for e in plan.simulations()]
    assert st["format"] == "crushbox.reference_status" and st["profile"] == "smoke"
    assert st["complete"] is False and st["manifest"] is False
    assert st["plan"] == sims
    assert st["missing"] == [n for n in sims if n in DROPPED]   # in the plan's order
    assert st["committed"] == [n for n in sims if n not in DROPPED]
    assert st["counts"] == {"plan": len(sims), "committed": len(sims) - 3, "missing": 3, "stale": 0}
    assert st["stale"] == {} and st["not_in_plan"] == []
    assert [sorted(e) for e in st["engines"]] == [["engine_commits", "engine_tree"]]
    assert st["engines"][0]["engine_commits"] == [ENGINE]
    assert "31 of 34 runs committed, 3 missing" in capsys.readouterr().out
    # the command line of `missing`: counts, and the targets of the missing runs
    r = subprocess.run([sys.executable, str(SCRIPTS / "accumulate.py"), "status", "--profile", "smoke",
                        "--reference", str(out.parent), "--label", "before"], capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout.strip() == "smoke before: 31 of 34 runs committed, 3 missing", r.stderr


def test_partial_collection_merges_then_keeps(tmp_path, plan, capsys):
    out = reference_copy(tmp_path, DROPPED, top=False)
    res = results(tmp_path, plan, DROPPED[:2])
    assert collect(res, out) == 0
    st = json.loads((out / "status.json").read_text())
    assert st["missing"] == ["validation_s100"] and not st["complete"]
    assert not (out / "manifest.json").exists()            # incomplete: no manifest yet
    for name in DROPPED[:2]:
        rec, _ = digest.load_record(out / "runs" / name / "digest.json")
        assert rec["digest"] == digest.digest(res / "runs" / f"{name}.h5")
        run = rec["run"]
        assert run["engine_commit"] == ENGINE and run["engine_tree"] == refdata.engine_tree(ENGINE)[0]
        assert run["config_digest"] == refdata.config_digest(plan.run_config(name))
        assert (out / "runs" / name / "summary.json").read_bytes() == (REF / "runs" / name / "summary.json").read_bytes()
    for name in (d.name for d in (REF / "runs").iterdir() if d.name not in DROPPED):   # the committed ones untouched
        assert files(out / "runs" / name) == files(REF / "runs" / name)
    # the last run completes it: manifest from the plan and the committed runs, claims on it
    res = results(tmp_path, plan, DROPPED)
    capsys.readouterr()
    assert collect(res, out) == 0
    assert "1 runs added, 2 already committed (identical)" in capsys.readouterr().out
    st = json.loads((out / "status.json").read_text())
    assert st["complete"] and st["manifest"] and st["missing"] == []
    man = json.loads((out / "manifest.json").read_text())
    ref = json.loads((REF / "manifest.json").read_text())
    assert {k: v for k, v in man.items() if k not in ("commit", "dirty")} == \
        {k: v for k, v in ref.items() if k not in ("commit", "dirty")}
    assert man["commit"] == make_manifest.repo_state(cwd=REPO)[0]
    for name in ("claims.json", "claims.md"):
        assert (out / name).is_file()
    # again with the same results: nothing changes
    before = files(out)
    assert collect(res, out) == 0
    assert "0 runs added, 3 already committed (identical)" in capsys.readouterr().out
    assert files(out) == before
    # and `fromdata` reproduces the claims from the accumulated data alone
    r = subprocess.run([sys.executable, str(SCRIPTS / "fromdata.py"), "--profile", "smoke",
                        "--reference", str(out.parent), "--out", str(tmp_path / "fromdata")],
                       capture_output=True, text=True, cwd=REPO)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "claims.md: byte for byte the committed one" in r.stdout


def test_a_differing_digest_is_refused(tmp_path, plan, capsys):
    out = reference_copy(tmp_path)
    res = results(tmp_path, plan, ["unbreakable_s150"])   # committed, and its stand-in differs
    before = files(out)
    assert collect(res, out) == 2
    err = capsys.readouterr().err
    assert "run unbreakable_s150: the result" in err and "differs from the committed" in err
    assert "/@config" in err or "/series" in err or "only in" in err    # the first differing item is named
    assert files(out) == before
    assert sorted(p.name for p in out.parent.iterdir()) == ["smoke"]   # no temporary folder left


def test_another_engine_is_refused(tmp_path, plan, capsys):
    out = reference_copy(tmp_path, DROPPED[:1], top=False)
    before = files(out)
    res = results(tmp_path, plan, DROPPED[:1], engine="0123456789ab")   # not a commit of this repository
    assert collect(res, out) == 2
    err = capsys.readouterr().err
    assert "different engines" in err and "0123456789ab" in err and ENGINE in err
    assert files(out) == before
    # a build of that engine is refused before `missing` runs anything
    stamp = tmp_path / "build" / "engine" / "generated" / "crushbox_commit.h"
    stamp.parent.mkdir(parents=True)
    stamp.write_text('#define CRUSHBOX_GIT_COMMIT "0123456789ab"\n')
    r = subprocess.run([sys.executable, str(SCRIPTS / "accumulate.py"), "targets", "--profile", "smoke",
                        "--reference", str(out.parent), "--build-dir", str(tmp_path / "build")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "is not the engine of the committed runs" in r.stderr and not r.stdout
    stamp.write_text(f'#define CRUSHBOX_GIT_COMMIT "{ENGINE}"\n')
    r = subprocess.run([sys.executable, str(SCRIPTS / "accumulate.py"), "targets", "--profile", "smoke",
                        "--reference", str(out.parent), "--build-dir", str(tmp_path / "build")],
                       capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout.split() == [plan.summary_path(DROPPED[0])], r.stderr


def test_one_engine_rules():
    same = refdata.same_engine
    assert same({"engine_tree": "t", "engine_commit": "a"}, {"engine_tree": "t", "engine_commit": "b"})
    assert not same({"engine_tree": "t", "engine_commit": "a"}, {"engine_tree": "u", "engine_commit": "a"})
    assert same({"engine_tree": None, "engine_commit": "a"}, {"engine_tree": "t", "engine_commit": "a"})
    assert not same({"engine_tree": None, "engine_commit": "a"}, {"engine_tree": "t", "engine_commit": "b"})
    assert refdata.engine_tree(f"{ENGINE}-dirty")[0] is None
    assert refdata.engine_tree("0123456789ab") == (None, "engine commit 0123456789ab is not in this repository")


def test_another_commit_with_the_same_engine_sources_merges(tmp_path, plan):
    """A later commit that left engine/ alone is the same engine: its runs merge."""
    tree = refdata.engine_tree(ENGINE)[0]
    log = subprocess.run(["git", "log", "--format=%h", "-n", "200"], cwd=REPO, capture_output=True, text=True).stdout
    other = next((c for c in log.split() if not ENGINE.startswith(c) and refdata.engine_tree(c)[0] == tree), None)
    if tree is None or other is None:
        pytest.skip(f"no other commit with {ENGINE}'s engine/ tree in this clone")
    out = reference_copy(tmp_path, DROPPED[:1], top=False)
    res = results(tmp_path, plan, DROPPED[:1], engine=other)
    assert collect(res, out) == 0
    assert digest.load_record(out / "runs" / DROPPED[0] / "digest.json")[0]["run"]["engine_tree"] == tree


def test_a_broken_committed_record_is_named(tmp_path, capsys):
    out = reference_copy(tmp_path)
    (out / "runs" / "q3.00_s200" / "digest.json").write_text("{")
    before = files(out)
    assert collect(tmp_path / "results" / "smoke", out) == 2
    assert "q3.00_s200/digest.json: not a JSON record" in capsys.readouterr().err
    assert files(out) == before


def test_manifest_from_data_is_the_committed_manifest(plan):
    ref = json.loads((REF / "manifest.json").read_text())
    man = make_manifest.manifest_from_data(plan, REF, REPO / "config" / "claims.yaml", ref["commit"], ref["dirty"])
    assert make_manifest.manifest_text(man) == (REF / "manifest.json").read_text(), (
        "the manifest built from data/reference/smoke differs from its committed manifest.json: the plan, "
        "config/claims.yaml or the profile's description changed since it was collected")


def test_manifest_from_data_takes_the_rules_inputs(tmp_path, plan):
    """manifest_from_data reads the config as the manifest rule passes it (workflow/rules/analysis.smk):
    the rule's command line, from a dry run, parses to the same profile, description, rate evidence
    and runs."""
    work = dry_workdir(tmp_path)
    r = snakemake_dry(work, "-p", "--forceall", "--", "results/smoke/manifest.json")
    line = [ln for ln in r.stdout.splitlines() if "make_manifest.py --profile" in ln]
    assert len(line) == 1, r.stdout + r.stderr
    import shlex
    a = make_manifest.build_parser().parse_args(shlex.split(line[0].split(" > ")[0])[2:])
    cfg = plan.config
    assert (a.profile, a.description, a.rate_evidence) == \
        (cfg["profile"], cfg.get("description", ""), (cfg.get("rate") or {}).get("evidence", ""))
    assert json.loads(a.runs_json) == json.loads(json.dumps(plan.manifest_runs(), sort_keys=True))


def dry_workdir(tmp_path: Path) -> Path:
    work = tmp_path / "work"
    work.mkdir()
    for name in ("config", "workflow", "analysis"):   # the Snakefile's relative paths and the rules' inputs
        (work / name).symlink_to(REPO / name)
    return work


def snakemake_dry(work: Path, *args):
    return subprocess.run(["snakemake", "-s", str(REPO / "workflow" / "Snakefile"), "-d", str(work), "-n", "--nolock",
                           "--cores", "1", "--configfile", "config/profiles/smoke.yaml", *args],
                          cwd=work, capture_output=True, text=True)


def test_missing_targets_run_exactly_the_missing_runs(tmp_path, plan):
    out = reference_copy(tmp_path, DROPPED, top=False)
    st = accumulate.status(plan, out)
    targets = accumulate.targets(plan, st)
    assert targets == [plan.summary_path(e["name"]) for e in plan.simulations() if e["name"] in DROPPED]
    assert accumulate.targets(plan, st, limit=2) == targets[:2]
    r = snakemake_dry(dry_workdir(tmp_path), "--", *targets)
    assert r.returncode == 0, r.stdout + r.stderr
    outputs = {w.strip(",") for ln in r.stdout.splitlines() if ln.strip().startswith("output:")
               for w in ln.split()[1:]}
    runs = {Path(p).stem for p in outputs if "/runs/" in p}
    states = {Path(p).stem for p in outputs if "/states/" in p}
    assert runs == set(DROPPED)
    assert states == {plan.simulation(n)["state"] for n in DROPPED}   # their specimens come along


def test_run_sh_missing(tmp_path, plan):
    """`bash scripts/run.sh missing smoke [N]` in a copy of the code with stand-ins for the
    build, the packages check and Snakemake (which here copies finished stand-in results into
    results/): counts before, the missing runs' targets through snakemake_lock.py, the merge,
    counts after."""
    root = tmp_path / "repo"
    skip = shutil.ignore_patterns("__pycache__", "*.pyc", ".snakemake")
    for d in ("analysis", "figures", "workflow", "config", "scripts"):
        shutil.copytree(REPO / d, root / d, ignore=skip)
    out = root / "data" / "reference" / "smoke"
    out.parent.mkdir(parents=True)
    shutil.move(reference_copy(tmp_path / "copy", DROPPED, top=False), out)
    stage = results(tmp_path / "stage", plan, DROPPED)
    fake = tmp_path / "bin"
    fake.mkdir()
    scripts = {"dpkg-query": "echo 'install ok installed'",
               "cmake": "mkdir -p build/engine/generated && touch build/build.ninja && "
                        f"echo '#define CRUSHBOX_GIT_COMMIT \"{ENGINE}\"' > build/engine/generated/crushbox_commit.h",
               "snakemake": f'echo "$@" >> {tmp_path}/snakemake.args && mkdir -p results && cp -r {stage} results/'}
    for name, text in scripts.items():
        (fake / name).write_text(f"#!/bin/sh\n{text}\n")
        (fake / name).chmod(0o755)
    env = {"PATH": f"{fake}:/usr/bin:/bin", "HOME": str(tmp_path)}
    r = subprocess.run(["bash", "scripts/run.sh", "missing", "smoke", "2"], cwd=root, capture_output=True,
                       text=True, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    args = (tmp_path / "snakemake.args").read_text().split()
    first_two = [plan.summary_path(e["name"]) for e in plan.simulations() if e["name"] in DROPPED][:2]
    assert args[args.index("--") + 1:] == first_two and "config/profiles/smoke.yaml" in args
    lines = r.stdout.splitlines()
    assert lines[0] == "smoke before: 31 of 34 runs committed, 3 missing"
    # the stand-in Snakemake finished all three: all are collected, and the collection is complete
    assert lines[-1] == "smoke after: 34 of 34 runs committed, 0 missing (complete)", r.stdout
    assert (out / "manifest.json").is_file() and json.loads((out / "status.json").read_text())["complete"]
    r = subprocess.run(["bash", "scripts/run.sh", "missing", "smoke"], cwd=root, capture_output=True,
                       text=True, env=env)
    assert r.returncode == 0 and "== nothing to run for profile smoke" in r.stdout, r.stdout + r.stderr
