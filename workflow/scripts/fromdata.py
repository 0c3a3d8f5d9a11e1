#!/usr/bin/python3
"""A profile's claims, the figures its summaries can draw and its index page, regenerated from
the committed reference data alone: no engine, no HDF5 result (docs/reference_data.md,
"Regenerating from the data").

    fromdata.py [--profile default] [--reference data/reference] [--out results/<profile>-fromdata]

Reads data/reference/<profile>/manifest.json and runs/<run>/summary.json and writes to OUT:

    manifest.json                        the reference's manifest, each run's `summary` pointing at
                                         its committed copy (its `result` left as the workflow wrote it)
    claims.json, claims.md               `python3 -m analysis.claims` on that manifest
    figures/<name>.{png,pdf,caption.md}  the figures that read only the manifest and the summaries
    index.html                           make_index.py; every other figure marked "needs the main job"

Everything is made in a temporary folder beside OUT, then each file is renamed into OUT, so a
failure leaves OUT as it was. Exit status: 0 done, and claims.md and claims.json are byte for
byte the committed ones; 1 done, but they differ (the first differing line is named: the
analysis changed since the reference was collected); 2 bad input (the profile, file or key
named; nothing written); 3 a step failed on valid input (its message shown; nothing written).
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import wfio  # noqa: F401  (imported for its effect: the repository on sys.path, for analysis/)
from analysis.manifest import run_of  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
PAPER = "paper"   # the profile of config/config.yaml alone (refdata.PAPER)

# What each figure script reads besides the manifest and the summaries, from the scripts
# themselves (figures/*.py; tests/workflow/test_fromdata.py checks every profile's figures are
# named here). Only these are drawn from the reference data:
SUMMARIES_ONLY = {"fig11_envelopes"}   # peaks from the summaries (figures/common.py peak)
# a study figure draws its "not run" panel from the manifest alone when the profile has no runs
# of its kind; with runs it draws their curves from the HDF5 results
NOT_RUN_WITHOUT = {"rate_independence": "rate", "scaling_effect": "scaling"}
NEEDS = {
    "fig04_psd": "the validation specimens' gradation and particle counts (HDF5 results)",
    "fig05_validation": "the validation runs' shear-stress curves (HDF5 results)",
    "fig06_fragments": "the engine's `crushbox fragments` output (the workflow's fragments.json), "
                       "not in the reference data",
    "fig07_crushed_3d": "the particles of the final state (HDF5 results)",
    "fig08_crushed_section": "the particles of the final state (HDF5 results)",
    "fig09_size_classes": "the particle sizes of the final state (HDF5 results)",
    "fig10_shear_stress": "the shear-stress curves (HDF5 results)",
    "fig12_height_change": "the height-change curves (HDF5 results)",
    "fig13_rose_vertical": "the contact snapshots (HDF5 results)",
    "fig14_rose_horizontal": "the contact snapshots (HDF5 results)",
    "rate_independence": "the rate runs' curves (HDF5 results)",
    "scaling_effect": "the scaling runs' curves and configs (HDF5 results)",
}
UNKNOWN = "not known to draw from the summaries alone (workflow/scripts/fromdata.py)"


class Bad(Exception):
    pass


class Failed(Exception):
    pass


def rel(p: Path) -> str:
    """A path as messages and the manifest name it: from the repository root when inside it."""
    try:
        return str(Path(p).resolve().relative_to(REPO))
    except ValueError:
        return str(Path(p).resolve())


def figure_names(profile: str) -> list[str]:
    """The profile's `figures` (config/config.yaml with its overlay merged, as Snakemake does);
    the paper profile's for a profile whose overlay is gone."""
    import refdata
    try:
        cfg = refdata.profile_config(profile)
    except ValueError:
        cfg = refdata.profile_config(PAPER)
    return list(cfg.get("figures") or [])


def plan_figures(names: list[str], kinds: set[str]) -> tuple[list[str], dict[str, str]]:
    """(the figures to draw, {figure: why it needs the main job}) for a manifest with runs of `kinds`."""
    draw, needs = [], {}
    for n in names:
        if n in SUMMARIES_ONLY or (n in NOT_RUN_WITHOUT and NOT_RUN_WITHOUT[n] not in kinds):
            draw.append(n)
        else:
            needs[n] = NEEDS.get(n, UNKNOWN)
    return draw, needs


def _json(path: Path, what: str):
    if not path.is_file():
        raise Bad(f"{rel(path)}: missing ({what})")
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as e:
        raise Bad(f"{rel(path)}: not JSON ({e})") from None


def reference_manifest(ref: Path, reference: Path, profile: str, need_claims: bool = True) -> dict:
    """The reference's manifest with every run's summary at its committed copy
    (runs/<run>/summary.json; an alias shares its run's, as collect_reference.py writes them);
    Bad naming the file and the key when something is missing. need_claims=False: for the
    collection that is about to write its claims (collect_reference.py --partial)."""
    path = ref / "manifest.json"
    if not path.is_file():
        have = sorted(p.name for p in reference.iterdir() if (p / "manifest.json").is_file()) \
            if reference.is_dir() else []
        raise Bad(f"profile {profile}: no reference data ({rel(path)} missing; collected: {', '.join(have) or 'none'}); "
                  f"collect it with `bash scripts/run.sh refdata {profile}` after its workflow has run")
    man = _json(path, "the reference's manifest")
    if not isinstance(man, dict) or not isinstance(man.get("runs"), list) or not man["runs"]:
        raise Bad(f"{rel(path)}: key runs: missing or not a list of runs")
    for key in ("profile", "commit"):
        if not isinstance(man.get(key), str):
            raise Bad(f"{rel(path)}: key {key}: missing (the claims page names it)")
    for i, e in enumerate(man["runs"]):
        if not isinstance(e, dict):
            raise Bad(f"{rel(path)}: runs[{i}]: not a run entry")
        try:
            run_of(e, rel(path), i)
        except SystemExit as x:
            raise Bad(str(x)) from None
        if "summary" not in e:
            raise Bad(f"{rel(path)}: runs[{i}] ({e['name']}) lacks summary")
        summary = ref / "runs" / (e.get("alias_of") or e["name"]) / "summary.json"
        if not isinstance(_json(summary, f"the summary of run {e['name']} of {rel(path)}"), dict):
            raise Bad(f"{rel(summary)}: not a run summary (a JSON object)")
        e["summary"] = rel(summary)
    for name in ("claims.md", "claims.json") if need_claims else ():   # what the regenerated claims are compared with
        if not (ref / name).is_file():
            raise Bad(f"{rel(ref / name)}: missing (collect_reference.py copies it with the manifest)")
    man["regenerated_from"] = rel(ref)
    return man


def step(cmd: list[str], what: str) -> None:
    p = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True)
    if p.returncode != 0:
        tail = "\n".join((p.stderr or p.stdout).strip().splitlines()[-6:])
        raise Failed(f"{what} failed (exit status {p.returncode}): {' '.join(cmd[1:3])}\n{tail}")


def first_difference(a: Path, b: Path) -> str | None:
    """None when the files are byte for byte the same, else where they first differ."""
    x, y = a.read_bytes(), b.read_bytes()
    if x == y:
        return None
    la, lb = x.decode("utf-8", "replace").splitlines(), y.decode("utf-8", "replace").splitlines()
    for i, (u, v) in enumerate(zip(la, lb)):
        if u != v:
            return f"line {i + 1} differs"
    return f"{len(la)} lines against {len(lb)}" if len(la) != len(lb) else "line endings differ"


def build(man: dict, profile: str, stage: Path) -> tuple[list[str], dict[str, str]]:
    """Everything in `stage`: manifest, claims, the drawable figures, index."""
    py = sys.executable
    manifest = stage / "manifest.json"
    manifest.write_text(json.dumps(man, indent=1) + "\n", encoding="utf-8")
    # the workflow's own command (workflow/rules/report.smk), so the same code writes the same bytes
    step([py, "-m", "analysis.claims", "--manifest", str(manifest), "--out-dir", str(stage)], "claims")
    names = figure_names(profile)
    draw, needs = plan_figures(names, {e["kind"] for e in man["runs"]})
    figs = stage / "figures"
    figs.mkdir()
    for n in draw:
        step([py, str(REPO / "figures" / f"{n}.py"), "--manifest", str(manifest), "--out-dir", str(figs)],
             f"figure {n}")
    ref = man["regenerated_from"]
    note = (f"Regenerated from the committed reference data `{ref}/` by `bash scripts/run.sh fromdata {profile}`, "
            "without the engine and without HDF5 results: the claims and the figures the summaries can draw; "
            "the others need the main job.")
    step([py, str(REPO / "workflow" / "scripts" / "make_index.py"), "--manifest", str(manifest),
          "--figures-dir", str(figs), "--figures", *names, "--claims-json", str(stage / "claims.json"),
          "--claims-md", str(stage / "claims.md"), "--needs-main-job", *[f"{n}:{r}" for n, r in needs.items()],
          "--note", note, "-o", str(stage / "index.html")], "index")
    return draw, needs


def install(stage: Path, out: Path, needs: dict[str, str]) -> None:
    """Each staged file renamed into `out` (figures first, the index last); outputs of a figure
    not drawn now are removed, so the page never shows a stale one."""
    files = sorted((p for p in stage.rglob("*") if p.is_file()),
                   key=lambda p: (p.name == "index.html", p.parent != stage / "figures", str(p)))
    for p in files:
        dest = out / p.relative_to(stage)
        dest.parent.mkdir(parents=True, exist_ok=True)
        os.replace(p, dest)
    for n in needs:
        for suffix in (".png", ".pdf", ".caption.md", ".json"):
            (out / "figures" / f"{n}{suffix}").unlink(missing_ok=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--profile", default="default", help="a collected profile: data/reference/PROFILE (default: default)")
    ap.add_argument("--reference", type=Path, default=REPO / "data" / "reference",
                    help="the folder of the collected profiles (default: data/reference)")
    ap.add_argument("--out", type=Path, help="the output folder (default: results/PROFILE-fromdata)")
    a = ap.parse_args(argv)
    t0 = time.monotonic()
    out = (a.out or REPO / "results" / f"{a.profile}-fromdata").resolve()
    ref = a.reference.resolve() / a.profile
    try:
        if not a.profile or "/" in a.profile or a.profile.startswith("."):
            raise Bad(f"profile {a.profile!r}: not a profile name")
        if out.is_relative_to(a.reference.resolve()):
            raise Bad(f"--out {rel(out)}: inside the reference data {rel(a.reference)} (it is only read)")
        man = reference_manifest(ref, a.reference.resolve(), a.profile)
    except Bad as e:
        print(f"fromdata: {e}", file=sys.stderr)
        return 2
    out.parent.mkdir(parents=True, exist_ok=True)
    stage = out.parent / f".{out.name}.tmp-{os.getpid()}"
    shutil.rmtree(stage, ignore_errors=True)
    try:
        stage.mkdir()
        draw, needs = build(man, a.profile, stage)
        diffs = {n: first_difference(stage / n, ref / n) for n in ("claims.md", "claims.json")}
        install(stage, out, needs)
    except Failed as e:
        print(f"fromdata: {e}", file=sys.stderr)
        return 3
    finally:
        shutil.rmtree(stage, ignore_errors=True)
    runs = len({e.get("alias_of") or e["name"] for e in man["runs"]})
    print(f"fromdata {a.profile}: {rel(ref)} ({runs} runs) -> {rel(out)} in {time.monotonic() - t0:.1f} s")
    for n, d in diffs.items():
        print(f"  {n}: " + ("byte for byte the committed one" if d is None else
                            f"DIFFERS from {rel(ref / n)} ({d}): the analysis changed since it was collected"))
    print(f"  figures drawn: {', '.join(draw) or 'none'}")
    print(f"  needs the main job: {', '.join(needs) or 'none'}")
    print(f"  open {rel(out / 'index.html')}")
    return 1 if any(d is not None for d in diffs.values()) else 0


if __name__ == "__main__":
    sys.exit(main())
