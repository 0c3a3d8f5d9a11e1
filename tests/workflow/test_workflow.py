"""The Snakemake workflow as a whole: the paper profile's DAG (dry run), the linter, and the
config schema stopping a bad value with the key's name. Needs `snakemake` (Debian package)."""
import json
from pathlib import Path

import pytest
import yaml

from snakemake_cli import SNAKEMAKE, job_counts, snakemake

REPO = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.skipif(SNAKEMAKE is None, reason="snakemake is not installed")




def dry_run(*configfiles, target=None):
    args = ["-n", "--forceall", "--cores", "2", "--quiet", "rules"]
    if configfiles:
        args += ["--configfile", *configfiles]
    if target:
        args.append(target)
    return snakemake(*args)


def test_paper_profile_dry_run():
    r = dry_run()
    assert r.returncode == 0, r.stdout + r.stderr
    c = job_counts(r.stdout + r.stderr)
    # 4 main specimens + 4 seed-scatter specimens; 3 validation specimens
    assert c["prepare"] == 8 and c["prepare_validation"] == 3
    # 24 main + 4 rate (x0.5, x2 for two groups) + 1 scaling (off) + 8 seed (seeds 2, 3)
    assert c["shear"] == 37 and c["shear_validation"] == 3
    assert c["summarise"] == 40
    for fig in ["fig04_psd", "fig05_validation", "fig06_fragments", "fig07_crushed_3d",
                "fig08_crushed_section", "fig09_size_classes", "fig10_shear_stress",
                "fig11_envelopes", "fig12_height_change", "fig13_rose_vertical", "fig14_rose_horizontal",
                "rate_independence", "scaling_effect"]:
        assert c[fig] == 1, fig
    for rule in ["manifest", "claims", "index", "parameters", "fragments"]:
        assert c[rule] == 1, rule
    assert c["vtk"] == 24


@pytest.mark.parametrize("profile", ["smoke", "default"])
def test_overlay_dry_run(profile):
    # A results root of its own: with the profile's real results already on disk (a second
    # run of the test command), the ancient() inputs leave only the run configs to plan.
    r = snakemake("-n", "--forceall", "--cores", "2", "--quiet", "rules",
                  "--configfile", f"config/profiles/{profile}.yaml", "--config", f"profile=dryrun_{profile}")
    assert r.returncode == 0, r.stdout + r.stderr
    c = job_counts(r.stdout + r.stderr)
    assert c["index"] == 1 and c["claims"] == 1


@pytest.mark.parametrize("profile", [None, "smoke", "default"])
def test_manifest_command_parses(profile):
    """The manifest rule's shell line, as Snakemake prints it, parses with make_manifest's own
    argument parser: an empty description or rate.evidence must stay one argument (the smoke
    profile has no rate.evidence; its unquoted empty value once broke the CI run)."""
    import importlib.util
    import shlex
    cfg = ["--configfile", f"config/profiles/{profile}.yaml"] if profile else []
    name = f"dryrun_manifest_{profile or 'paper'}"
    r = snakemake("-n", "-p", "--forceall", "--cores", "2", *cfg, "--config", f"profile={name}",
                  "--", f"results/{name}/manifest.json")
    assert r.returncode == 0, r.stdout + r.stderr
    lines = [ln for ln in r.stdout.splitlines() if "make_manifest.py --profile" in ln]
    assert len(lines) == 1, r.stdout
    argv = shlex.split(lines[0].split(" > ")[0])
    assert argv[1] == "workflow/scripts/make_manifest.py"
    spec = importlib.util.spec_from_file_location("make_manifest", REPO / argv[1])
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    a = mod.build_parser().parse_args(argv[2:])
    assert a.profile == name
    assert a.output == f"results/{name}/manifest.json"
    assert isinstance(json.loads(a.runs_json), list) and json.loads(a.runs_json)
    expected = {"default": "docs/protocol.md"}.get(profile)
    assert (a.rate_evidence.startswith(expected) if expected else a.rate_evidence == ""), a.rate_evidence


@pytest.mark.parametrize("profile, shears, compares, study_compares", [
    ("study_scatter", 178, 29, 0), ("study_start", 6, 1, 0), ("study_stiffness", 59, 11, 15),
    ("study_growth", 135, 27, 0)])
def test_protocol_study_dry_run(profile, shears, compares, study_compares):
    """A protocol study plans its prepares, shears, tables and comparisons (a comparison with
    another study reads that study's committed table on a machine that never ran it), and
    nothing of the figures."""
    r = snakemake("-n", "--forceall", "--cores", "2", "--quiet", "rules", "--configfile",
                  f"config/profiles/{profile}.yaml", "--config", f"profile=dryrun_{profile}", "--", "protocol")
    assert r.returncode == 0, r.stdout + r.stderr
    c = job_counts(r.stdout + r.stderr)
    assert c["shear"] == shears
    assert c.get("protocol_compare", 0) == compares and c.get("protocol_compare_study", 0) == study_compares
    assert c.get("protocol_plot", 0) == compares and c.get("protocol_plot_study", 0) == study_compares
    assert c.get("protocol_series", 0) == {"study_growth": 8, "study_stiffness": 1}.get(profile, 0)
    assert "claims" not in c and "manifest" not in c


def protocol_dry_run_with(tmp_path, profile: str, overlay: str):
    """A protocol study's dry run with an overlay on its profile: (return code, output)."""
    path = tmp_path / "overlay.yaml"
    path.write_text(overlay)
    r = snakemake("-n", "--cores", "2", "--quiet", "rules", "--configfile", f"config/profiles/{profile}.yaml",
                  str(path), "--config", f"profile=dryrun_overlay_{profile}", "--", "protocol")
    return r.returncode, r.stdout + r.stderr


def test_a_series_must_list_tables_of_the_profile(tmp_path):
    rc, out = protocol_dry_run_with(tmp_path, "study_growth", "series: {growth: [g05, g99]}\n")
    assert rc != 0 and "series.growth" in out and "must list tables of this profile" in out


def test_protocol_compare_names_only_the_first_table_of_another_study(tmp_path):
    rc, out = protocol_dry_run_with(tmp_path, "study_stiffness", "compare: [[ensemble, study_scatter/ensemble]]\n")
    assert rc != 0 and "only the first table may be another study's" in out


def test_lint_clean_but_for_software_deployment():
    """Every lint but one is fixed; the one left asks for a conda env or container per rule,
    which this project does not use (its software comes from Debian packages, scripts/run.sh)."""
    r = snakemake("--lint", "json", "--configfile", "config/profiles/smoke.yaml")
    lints = json.loads(r.stdout)
    titles = {l["title"] for item in lints["rules"] for l in item["lints"]}
    titles |= {l["title"] for item in lints["snakefiles"] for l in item["lints"]}
    assert titles <= {"Specify a conda environment or container for each rule."}, titles


@pytest.mark.parametrize("overlay, key", [
    ("main:\n  axial_stresses_kPa: [150, -200]\n", "['main']['axial_stresses_kPa'][1]"),
    ("main:\n  groups: [unbreakable, q3]\n", "['main']['groups'][1]"),
    ("threads: {prepare: 0}\n", "['threads']['prepare']"),
    ("seeds: {enabled: yes, seeds: [1]}\n", "['seeds']['seeds']"),
    ("shear_velocity_mm_s: 10\n", "'shear_velocity_mm_s' was unexpected"),
    ("main:\n  run: {sheer: {velocity_mm_s: 10}}\n", "'sheer'"),
])
def test_schema_rejects_bad_value_naming_the_key(tmp_path, overlay, key):
    bad = tmp_path / "bad.yaml"
    bad.write_text(overlay)
    r = dry_run("config/profiles/smoke.yaml", str(bad))
    out = r.stdout + r.stderr
    assert r.returncode != 0
    assert "Error validating config file" in out, out
    assert key in out, out


def test_engine_key_typo_fails_the_dry_run_naming_the_key(tmp_path):
    """The schema checks section names only; the engine's key list (engine_keys.json) the rest."""
    bad = tmp_path / "typo.yaml"
    bad.write_text("main:\n  run:\n    box: {widht_mm: 88}\n")
    r = dry_run("config/profiles/smoke.yaml", str(bad))
    out = r.stdout + r.stderr
    assert r.returncode != 0, out
    assert "main.run.box.widht_mm: not an engine run key (known here: width_mm, height_mm" in out, out


def test_plan_errors_are_workflow_errors(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("vtk: {runs: [no_such_run]}\n")
    r = dry_run("config/profiles/smoke.yaml", str(bad))
    assert r.returncode != 0 and "vtk.runs" in r.stdout + r.stderr


TREND = """trends:
  rate:
    x_label: shear velocity [mm/s]
    log_x: true
    measures: [weibull_crushed_q5.50]
    lines:
      x 1: {study_stiffness/a00: 200, %s: 100}
      x 0.1: {study_scatter/a00: 200}
"""


def test_a_trend_reads_finished_tables_and_plans_no_run(tmp_path):
    """PROFILE/TABLE, this profile's too, is the committed copy on a machine without the
    result; a plain name is this profile's own table, made from its runs."""
    for second, shears in (("study_stiffness/v100a00", 0), ("v100a00", 3)):
        path = tmp_path / "trend.yaml"
        path.write_text(TREND % second)
        r = snakemake("-n", "--cores", "2", "--quiet", "rules", "--configfile", "config/profiles/study_stiffness.yaml",
                      str(path), "--config", "profile=dryrun_trend", "--", "trends")
        assert r.returncode == 0, r.stdout + r.stderr
        c = job_counts(r.stdout + r.stderr)
        own = yaml.safe_load((REPO / "config/profiles/study_stiffness.yaml").read_text()).get("trends") or {}
        # the overlay's trend beside the profile's own, which read committed tables only
        assert c["protocol_trend"] == 1 + len(own) and c.get("shear", 0) == shears, c


def test_a_trend_must_name_tables_of_the_profile_or_of_a_study(tmp_path):
    path = tmp_path / "trend.yaml"
    path.write_text(TREND % "v99a00")
    r = snakemake("-n", "--cores", "2", "--quiet", "rules", "--configfile", "config/profiles/study_stiffness.yaml",
                  str(path), "--config", "profile=dryrun_trend", "--", "trends")
    assert r.returncode != 0 and "trends.rate.lines.x 1: 'v99a00' is neither a table" in r.stdout + r.stderr
