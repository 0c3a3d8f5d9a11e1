"""The sensitivity alternatives (docs/sensitivity.md): each undoes one departure of the default
profile on the cells its claims read, pairs with the default's specimens where the prepared
state is the same, and plans as workflow targets; the table script on hand-made claims.json
files and on the committed smoke reference, without the engine."""
import json
import os
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

import sensitivity as S
from runs import Plan, deep_merge, group_q0
from trust_table import load_departures

from snakemake_cli import SNAKEMAKE, job_counts, snakemake

REPO = Path(__file__).resolve().parents[2]
SCRIPTS = REPO / "workflow" / "scripts"
ALT_DIR = REPO / "config" / "profiles" / "sensitivity"
DEPARTURES = REPO / "config" / "departures.yaml"
IDS = [f"C{i}" for i in range(1, 15)]
PY = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable

# What each alternative may change in a run config against the default's, as dotted key paths:
# its one departure. The stiffness alternative also halves the velocity, because 200 mm/s is
# quasi-static at x 0.1 and not at x 1 (docs/protocol.md section 5): the same rate departure,
# kept quasi-static at the new stiffness.
CHANGES = {
    "stiffness": {"contact.stiffness_scale", "shear.velocity_mm_s"},
    "damping": {"shear.local_damping"},
    "growth": {"crushing.growth_ms"},
    "d_lim": {"crushing.d_lim_mm"},
    "rate": {"shear.velocity_mm_s"},
    "strength spread": {"crushing.deterministic"},
}


def load(*overlays):
    cfg = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    for o in overlays:
        cfg = deep_merge(cfg, yaml.safe_load((REPO / "config" / "profiles" / f"{o}.yaml").read_text()))
    return cfg


def diff(a, b, where=""):
    """Dotted paths where two configs differ."""
    if isinstance(a, dict) and isinstance(b, dict):
        out = set()
        for k in set(a) | set(b):
            out |= diff(a.get(k), b.get(k), f"{where}.{k}" if where else k)
        return out
    return set() if a == b else {where}


@pytest.fixture(scope="module")
def default():
    cfg = load("default")
    plan = Plan(cfg)
    deps = load_departures(str(DEPARTURES))
    keys = json.loads((REPO / "workflow" / "schemas" / "engine_keys.json").read_text())
    return cfg, plan, deps, S.plan_all(str(ALT_DIR), cfg, plan, deps, keys)


def claim_cells(cid: str, groups: list[str], stresses: list) -> set[tuple]:
    """The (group, stress) cells a claim reads (analysis/claims/*.py, config/claims.yaml)."""
    c = yaml.safe_load((REPO / "config" / "claims.yaml").read_text())
    allc = {(g, float(s)) for g in groups for s in stresses}
    breakable = {x for x in allc if group_q0(x[0]) is not None}
    return {
        "C1": breakable, "C2": breakable, "C7": breakable,
        "C3": {x for x in allc if x[0] in c["C3"]["groups"]},
        "C4": {(c["C4"]["group"], float(c["C4"]["sigma_kPa"])), (c["C4"]["group"], float(c["C4"]["sigma_more_kPa"]))},
        "C11": {x for x in allc if x[0] in (c["C11"]["similar_group"], c["C11"]["spread_group"])},
        "C14": {(c["C14"]["group"], float(s)) for s in c["C14"]["sigma_kPa"]},
    }.get(cid, allc)   # C5, C6, C8, C9, C10, C12, C13 compare every group at every stress


# ------------------------------------------------------------------ the alternatives

def test_one_alternative_per_departure(default):
    _, _, deps, alts = default
    kinds = [a.spec.get("departure") or a.spec["reading"] for a in alts.values()]
    assert sorted(kinds) == sorted(CHANGES), kinds
    profiles = {p.stem for p in (REPO / "config" / "profiles").glob("*.yaml")} | {"paper"}
    assert not set(alts) & profiles   # data/reference/<name>/ is an alternative's or a profile's


def test_each_alternative_changes_exactly_its_departure(default):
    """Every run an alternative makes differs from the default's run of that cell in its
    departure's keys only (resolved engine configs), and every specimen it prepares itself
    differs from the default's only in the contact stiffness."""
    _, plan, _, alts = default
    for name, a in alts.items():
        kind = a.spec.get("departure") or a.spec["reading"]
        seen = set()
        for run, e in a.runs.items():
            d = plan.simulation(run)
            assert (d["group"], d["sigma_kPa"], d["seed"], d["state"]) == (e["group"], e["sigma_kPa"], e["seed"], e["state"])
            changed = diff(S._strip(e["config"]), S._strip(d["config"]))
            assert changed and changed <= CHANGES[kind], (name, run, changed)
            seen |= changed
        assert seen == CHANGES[kind], (name, seen)
        for st in a.own_states:
            assert diff(S._prepared(a.plan.states[st]), S._prepared(plan.states[st])) == {"contact.stiffness_scale"}
        if kind == "rate":
            assert {e["group"] for e in a.runs.values()} == {"q3.00"}
            assert sorted({e["shear_velocity_mm_s"] for e in a.runs.values()}) == [77.5, 89.4, 100.0, 109.5]


def test_shear_stage_alternatives_reshear_the_default_specimens(default):
    _, plan, _, alts = default
    for name, a in alts.items():
        if name == "stiffness_x1":
            # its own 12 specimens at x 1, the default's names and seeds
            assert a.own_states == sorted(s for s in plan.states if not s.startswith("validation")) \
                and len(a.own_states) == 12
            assert all(a.state_path(s).startswith("results/default/sensitivity/stiffness_x1/states/") for s in a.own_states)
        else:
            assert a.own_states == [], name
            assert {a.state_path(e["state"]) for e in a.runs.values()} <= {plan.state_path(s) for s in plan.states}


def test_cells_are_the_claims_cells_on_the_default_seeds(default):
    """An alternative runs (or leaves identical) every cell the claims it touches read, on the
    default's seeds of each group (at least 3 but for the groups the default shears on 2), so
    its runs pair with the default's; only the stiffness alternative leaves the claims that read
    the whole matrix to later (docs/sensitivity.md, "Budget")."""
    cfg, plan, deps, alts = default
    groups, stresses = cfg["main"]["groups"], cfg["main"]["axial_stresses_kPa"]
    seeds = plan.group_seeds(1)
    deferred = {"stiffness_x1": {"C1", "C2", "C5", "C7", "C8"}, "dlim_1mm": {"C1", "C2"}}
    for name, a in alts.items():
        for e in a.runs.values():
            cell_seeds = sorted(x["seed"] for x in a.runs.values()
                                if (x["group"], x["sigma_kPa"]) == (e["group"], e["sigma_kPa"]))
            assert cell_seeds == seeds[e["group"]] and len(cell_seeds) >= 2
        covered = {(r["group"], float(r["sigma_kPa"])) for r in a.runs.values()}
        covered |= {(g, float(s)) for g in groups for s in stresses if S.cell_key(g, s) in a.cells_unchanged}
        for cid in S.touched_claims(a.spec, deps):
            missing = claim_cells(cid, groups, stresses) - covered
            assert bool(missing) == (cid in deferred.get(name, set())), (name, cid, sorted(missing))
    assert len(alts["stiffness_x1"].runs) == 26 and len(alts["dlim_1mm"].runs) == 26
    assert {n: len(a.runs) for n, a in alts.items() if n not in ("stiffness_x1", "dlim_1mm")} == {
        "damping_07": 60, "growth_135ms": 48, "velocity_by_group": 12, "strength_deterministic": 48}


def test_manifest_has_the_whole_matrix(default):
    _, plan, deps, alts = default
    matrix = [m for m in plan.manifest_runs() if m["kind"] in ("main", "ensemble")]
    for name, a in alts.items():
        runs = a.manifest_runs()
        assert [(m["group"], m["sigma_kPa"], m["seed"], m["kind"]) for m in runs] == \
               [(m["group"], m["sigma_kPa"], m["seed"], m["kind"]) for m in matrix]
        ours = [m for m in runs if m.get("alternative") == name]
        assert len(ours) == len(a.runs)
        assert all(m["summary"].startswith(f"results/default/sensitivity/{name}/summaries/") for m in ours)
        assert len(a.kept_summaries()) == len(matrix) - len(a.runs)
        b = a.block(deps)
        assert b["alternative"] == name and b["cells_run"] and set(b["claims"]) <= set(IDS)


def write(path: Path, text: str) -> str:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return str(path)


ALT_TEXT = """profile: p
{kind}
label: {label}
description: test
cells:
  - groups: [q3.00]
overlay:
  crushing: {{growth_ms: 9}}
"""


@pytest.mark.parametrize("text, key", [
    (ALT_TEXT.format(kind="departure: growth", label="x") + "colour: red\n", "colour: unknown key"),
    (ALT_TEXT.format(kind="departure: growth\nreading: r", label="x"), "departure / reading"),
    (ALT_TEXT.format(kind="reading: r", label="x"), "claims: a reading needs"),
    (ALT_TEXT.format(kind="departure: growth", label="x").replace("crushing: {growth_ms: 9}",
                                                                  "main: {groups: [q3.00]}"), "overlay.main.groups"),
    (ALT_TEXT.format(kind="departure: growth", label="x").replace("cells:\n  - groups: [q3.00]\n",
                                                                  "cells: [{group: [q3.00]}]\n"), "cells[0]"),
])
def test_bad_alternative_file_names_file_and_key(tmp_path, text, key):
    path = write(tmp_path / "alt.yaml", text)
    with pytest.raises(S.BadAlternative) as e:
        S.read(path)
    assert path in str(e.value) and key in str(e.value)


def test_bad_alternative_plan_names_file_and_key(tmp_path, default):
    cfg, plan, deps, _ = default
    d = tmp_path / "alts"
    write(d / "nosuch.yaml", ALT_TEXT.format(kind="departure: nosuch", label="x").replace("profile: p", "profile: default"))
    with pytest.raises(S.BadAlternative, match=r"nosuch.yaml: departure: 'nosuch' is no id"):
        S.plan_all(str(d), cfg, plan, deps)
    os.remove(d / "nosuch.yaml")
    write(d / "same.yaml", ALT_TEXT.format(kind="departure: growth", label="x").replace("profile: p", "profile: default")
          .replace("growth_ms: 9", "growth_ms: 4.5"))
    with pytest.raises(S.BadAlternative, match=r"same.yaml: cells: .*changes nothing"):
        S.plan_all(str(d), cfg, plan, deps)
    os.remove(d / "same.yaml")
    write(d / "typo.yaml", ALT_TEXT.format(kind="departure: growth", label="x").replace("profile: p", "profile: default")
          .replace("growth_ms: 9", "growth_msec: 9"))
    keys = json.loads((REPO / "workflow" / "schemas" / "engine_keys.json").read_text())
    with pytest.raises(S.BadAlternative, match=r"typo.yaml: overlay.crushing.growth_msec: not an engine run key"):
        S.plan_all(str(d), cfg, plan, deps, keys)


# ------------------------------------------------------------------ the table

def claims_json(verdicts: dict | None = None, runs: dict | None = None, drop: str | None = None) -> str:
    verdicts, runs = verdicts or {}, runs or {}
    return json.dumps({"profile": "p", "commit": "0123456789abcdef", "claims": [
        {"id": c, "verdict": verdicts.get(c, "pass"), "runs": runs.get(c, ["q3.00_s150"]), "parts": []}
        for c in IDS if c != drop]})


def table_world(tmp_path: Path) -> dict:
    """Three alternatives of profile p: alt_a undoes departure a (C1, C2), alt_b departure b
    (C2), alt_r a reading touching C3 that has not run."""
    deps = write(tmp_path / "departures.yaml", yaml.safe_dump({"departures": [
        {"id": "a", "name": "dep A", "claims": ["C1", "C2"]},
        {"id": "b", "name": "dep B", "claims": ["C2"]}]}))
    alts = tmp_path / "alternatives"
    write(alts / "alt_a.yaml", ALT_TEXT.format(kind="departure: a", label="A undone"))
    write(alts / "alt_b.yaml", ALT_TEXT.format(kind="departure: b", label="B undone"))
    write(alts / "alt_r.yaml", ALT_TEXT.format(kind="reading: r\nclaims: [C3]", label="R read"))
    write(alts / "other.yaml",
          ALT_TEXT.format(kind="departure: a", label="another profile's").replace("profile: p", "profile: q"))
    out = tmp_path / "results"
    write(out / "claims.json", claims_json())
    write(out / "sensitivity" / "alt_a" / "claims.json",
          claims_json({"C1": "fail", "C3": "inconclusive"}, {"C1": ["q3.00_s150", "q3.00_s200"], "C2": ["q5.50_s150"]}))
    write(out / "sensitivity" / "alt_a" / "manifest.json", json.dumps({"sensitivity": {
        "alternative": "alt_a", "cells_run": ["q3.00_s150"], "cells_not_run": ["q3.00_s200"]}}))
    write(out / "sensitivity" / "alt_b" / "claims.json", claims_json())
    return {"deps": deps, "alts": str(alts), "out": out}


def table(w: dict, *extra, default=None):
    args = [PY, str(SCRIPTS / "sensitivity_table.py"), "--profile", "p", "--alternatives", w["alts"],
            "--departures", w["deps"], "--default", default or str(w["out"] / "claims.json"),
            "--alt-dir", str(w["out"] / "sensitivity"), *extra]
    return subprocess.run(args, capture_output=True, text=True, cwd=REPO)


def rows(md: str) -> dict[str, list[str]]:
    out = {}
    for line in md.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if cells[0].split(":")[0] in IDS:
            out[cells[0].split(":")[0]] = cells[1:]
    return out


def test_table_verdicts_robust_and_not_run(tmp_path):
    w = table_world(tmp_path)
    o, j = tmp_path / "sensitivity.md", tmp_path / "sensitivity.json"
    r = table(w, "-o", str(o), "--json", str(j))
    assert r.returncode == 0, r.stderr
    md = o.read_text()
    head = next(line for line in md.splitlines() if line.startswith("| claim |"))
    # columns in config/departures.yaml's order, readings after; another profile's left out
    assert head == "| claim | p | A undone | B undone | R read | robust |"
    t = rows(md)
    assert len(t) == 14
    # C1: alt_a (departure a) fails where the default passes, on a mixed matrix (‡)
    assert t["C1"] == ["pass", "fail ‡", "pass", "not run", "decided by dep A; on a mixed matrix: dep A"]
    # C2: both departures that touch it keep the verdict; alt_a read none of its own runs there (=)
    assert t["C2"] == ["pass", "pass =", "pass", "not run", "robust"]
    # C3: the reading that touches it has not run; alt_a changes it though a does not touch it
    assert t["C3"] == ["pass", "inconclusive", "pass", "not run",
                       "open; not run: r; also changed by dep A (not listed as touching it)"]
    assert t["C4"][-1] == "no alternative touches it"
    data = json.loads(j.read_text())
    assert [c["name"] for c in data["columns"]] == ["alt_a", "alt_b", "alt_r"]
    assert [c["run"] for c in data["columns"]] == [True, True, False]


def test_table_reads_the_committed_layout(tmp_path):
    """data/reference/<alternative>/claims.json beside data/reference/<profile>/claims.json:
    a fresh clone rebuilds the table without the engine."""
    w = table_world(tmp_path)
    ref = tmp_path / "reference"
    shutil.copytree(w["out"] / "sensitivity", ref)
    (ref / "p").mkdir()
    shutil.copy(w["out"] / "claims.json", ref / "p" / "claims.json")
    r = subprocess.run([PY, str(SCRIPTS / "sensitivity_table.py"), "--profile", "p", "--alternatives", w["alts"],
                        "--departures", w["deps"], "--default", str(ref / "p" / "claims.json"),
                        "--alt-dir", str(ref)], capture_output=True, text=True, cwd=REPO)
    assert r.returncode == 0, r.stderr
    assert rows(r.stdout)["C1"][-1].startswith("decided by dep A")


@pytest.mark.parametrize("breakage, message", [
    ("missing_claim", "the claims must be C1–C14"),
    ("bad_verdict", "C5: verdict 'maybe'"),
    ("wrong_manifest", "sensitivity.alternative: 'alt_b', not 'alt_a'"),
    ("bad_alternative", "alt_b.yaml: colour: unknown key"),
    ("unknown_departure", "alt_b.yaml: departure: 'zz' is no id"),
    ("no_default", "the profile's claims.json is missing"),
])
def test_table_bad_input_exits_2_and_writes_nothing(tmp_path, breakage, message):
    w = table_world(tmp_path)
    alt_a = w["out"] / "sensitivity" / "alt_a"
    default = None
    if breakage == "missing_claim":
        write(alt_a / "claims.json", claims_json(drop="C14"))
    elif breakage == "bad_verdict":
        write(alt_a / "claims.json", claims_json({"C5": "maybe"}))
    elif breakage == "wrong_manifest":
        write(alt_a / "manifest.json", json.dumps({"sensitivity": {"alternative": "alt_b", "cells_run": [],
                                                                   "cells_not_run": []}}))
    elif breakage == "bad_alternative":
        write(Path(w["alts"]) / "alt_b.yaml", ALT_TEXT.format(kind="departure: b", label="B") + "colour: red\n")
    elif breakage == "unknown_departure":
        write(Path(w["alts"]) / "alt_b.yaml", ALT_TEXT.format(kind="departure: zz", label="B"))
    else:
        default = str(tmp_path / "nowhere" / "claims.json")
    o = tmp_path / "sensitivity.md"
    r = table(w, "-o", str(o), default=default)
    assert r.returncode == 2, r.stdout + r.stderr
    assert message in r.stderr and not o.exists()


def test_chain_on_the_committed_smoke_reference(tmp_path):
    """The whole chain but the engine, on data/reference/smoke: an alternative's manifest
    (sensitivity_manifest.py), the claims checker on it, and the table. Its runs are stood in
    for by the reference's own summaries, so every verdict must be the profile's."""
    ref = REPO / "data" / "reference" / "smoke"
    cfg = load("smoke")
    plan = Plan(cfg)
    alts = tmp_path / "alternatives"
    write(alts / "growth_test.yaml",
          ALT_TEXT.format(kind="departure: growth", label="G").replace("profile: p", "profile: smoke"))
    deps = load_departures(str(DEPARTURES))
    a = S.plan_all(str(alts), cfg, plan, deps)["growth_test"]
    out = tmp_path / "sensitivity"
    runs = a.manifest_runs()
    for m in runs:   # the reference's summaries, at absolute paths (analysis/manifest.py resolve)
        src = ref / "runs" / m["name"] / "summary.json"
        if m.get("alternative"):
            m["summary"] = write(out / "growth_test" / "summaries" / f"{m['name']}.json", src.read_text())
        else:
            m["summary"] = str(src)
    base = [dict(m, summary=str(ref / "runs" / m["name"] / "summary.json")) for m in plan.manifest_runs()
            if m["kind"] in ("main", "ensemble")]
    env = dict(os.environ, PYTHONPATH=str(REPO))
    claims = str(REPO / "config" / "claims.yaml")
    # the profile's own manifest as the workflow writes it, and the alternative's
    for script, extra, rs, d in [("make_manifest.py", [], base, tmp_path / "profile"),
                                 ("sensitivity_manifest.py", ["--sensitivity-json", json.dumps(a.block(deps))], runs,
                                  out / "growth_test")]:
        man = d / "manifest.json"
        r = subprocess.run([PY, str(SCRIPTS / script), "--profile", "smoke", "--description", "test",
                            "--runs-json", json.dumps(rs), *extra, "--claims", claims, "-o", str(man)],
                           capture_output=True, text=True, cwd=REPO, env=env)
        assert r.returncode == 0, r.stderr
        r = subprocess.run([PY, "-m", "analysis.claims", "--manifest", str(man), "--out-dir", str(d)],
                           capture_output=True, text=True, cwd=REPO, env=env)
        assert r.returncode == 0, r.stderr
    assert json.loads((out / "growth_test" / "manifest.json").read_text())["sensitivity"]["cells_run"] == \
        ["q3.00_s150", "q3.00_s200", "q3.00_s250", "q3.00_s300"]
    r = subprocess.run([PY, str(SCRIPTS / "sensitivity_table.py"), "--profile", "smoke", "--alternatives", str(alts),
                        "--default", str(tmp_path / "profile" / "claims.json"), "--alt-dir", str(out)],
                       capture_output=True, text=True, cwd=REPO)
    assert r.returncode == 0, r.stderr
    t = rows(r.stdout)
    for cid in IDS:
        assert t[cid][1].rstrip(" ‡=") == t[cid][0], (cid, t[cid])
    for cid in ("C5", "C6", "C9"):    # growth's claims: the same verdicts, on a mixed matrix
        assert t[cid][-1] == "robust; on a mixed matrix: growth 4.5 ms", t[cid]
    # C3 reads only q5.00 and q5.50, which the alternative did not shear: the default's inputs
    assert t["C3"][1].endswith("=")


def test_manifest_script_bad_input_exits_2(tmp_path):
    o = tmp_path / "m.json"
    r = subprocess.run([PY, str(SCRIPTS / "sensitivity_manifest.py"), "--profile", "x", "--runs-json", "[",
                        "--sensitivity-json", "{}", "--claims", str(REPO / "config" / "claims.yaml"), "-o", str(o)],
                       capture_output=True, text=True, cwd=REPO)
    assert r.returncode == 2 and str(o) in r.stderr and not o.exists()
    r = subprocess.run([PY, str(SCRIPTS / "sensitivity_manifest.py"), "--profile", "x", "--runs-json", "[]",
                        "--sensitivity-json", "{}", "--claims", str(REPO / "config" / "claims.yaml"), "-o", str(o)],
                       capture_output=True, text=True, cwd=REPO)
    assert r.returncode == 2 and "lacks alternative" in r.stderr and not o.exists()


# ------------------------------------------------------------------ the workflow



# A results root of its own (a real results/default/ would cut the DAG at its ancient() inputs),
# with the default profile's alternatives.
DRY = ["-n", "--forceall", "--cores", "2", "--quiet", "rules", "--configfile", "config/profiles/default.yaml",
       "--config", "profile=dryrun_sensitivity", "sensitivity={profile: default}"]


@pytest.mark.skipif(SNAKEMAKE is None, reason="snakemake is not installed")
def test_sensitivity_dry_run():
    r = snakemake(*DRY, "--", "sensitivity")
    assert r.returncode == 0, r.stdout + r.stderr
    c = job_counts(r.stdout + r.stderr)
    # 26 + 60 + 26 + 48 + 12 + 48 shears; only stiffness x 1 prepares its own 12 specimens
    assert c["sensitivity_shear"] == 220 and c["sensitivity_summarise"] == 220
    assert c["sensitivity_prepare"] == 12 and c["sensitivity_run_config"] == 232
    assert c["sensitivity_manifest"] == 6 and c["sensitivity_claims"] == 6 and c["sensitivity_table"] == 1
    # the default's own runs and claims, which the alternatives' manifests keep and the table reads
    assert c["prepare"] == 12 and c["shear"] == 60 and c["claims"] == 1
    assert not any(k.startswith("fig") for k in c) and "index" not in c


@pytest.mark.skipif(SNAKEMAKE is None, reason="snakemake is not installed")
def test_one_alternative_target_and_the_main_job_untouched():
    r = snakemake(*DRY, "--", "sensitivity_velocity_by_group")
    assert r.returncode == 0, r.stdout + r.stderr
    c = job_counts(r.stdout + r.stderr)
    assert c["sensitivity_shear"] == 12 and "sensitivity_prepare" not in c and c["sensitivity_claims"] == 1
    assert c["prepare"] == 12 and c["shear"] == 48 and "claims" not in c and "sensitivity_table" not in c
    r = snakemake(*DRY)
    assert r.returncode == 0, r.stdout + r.stderr
    assert not any(k.startswith("sensitivity") for k in job_counts(r.stdout + r.stderr))


@pytest.mark.skipif(SNAKEMAKE is None, reason="snakemake is not installed")
def test_manifest_command_parses():
    """The manifest rule's shell line, as Snakemake prints it, parses with the script's own
    parser (descriptions with ×, quotes and an empty rate evidence stay one argument each)."""
    import importlib.util
    name = "dryrun_sensitivity"
    r = snakemake(*[x for x in DRY if x not in ("--quiet", "rules")], "-p", "--",
                  f"results/{name}/sensitivity/stiffness_x1/manifest.json")
    assert r.returncode == 0, r.stdout + r.stderr
    lines = [ln for ln in r.stdout.splitlines() if "sensitivity_manifest.py --profile" in ln]
    assert len(lines) == 1, r.stdout
    argv = shlex.split(lines[0].split(" > ")[0])
    spec = importlib.util.spec_from_file_location("sensitivity_manifest", REPO / argv[1])
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    a = mod.build_parser().parse_args(argv[2:])
    assert a.profile == f"{name}/sensitivity/stiffness_x1"
    block = json.loads(a.sensitivity_json)
    assert block["alternative"] == "stiffness_x1" and block["departure"] == "stiffness"
    runs = json.loads(a.runs_json)
    assert len(runs) == 60 and sum(1 for m in runs if m.get("alternative")) == 26


@pytest.mark.skipif(SNAKEMAKE is None, reason="snakemake is not installed")
def test_a_profile_without_alternatives_says_so():
    r = snakemake("-n", "--cores", "2", "--configfile", "config/profiles/smoke.yaml", "--config",
                  "profile=dryrun_sensitivity_smoke", "--", "sensitivity")
    assert r.returncode != 0
    assert "profile dryrun_sensitivity_smoke has no alternatives" in r.stdout + r.stderr
