#!/usr/bin/python3
"""Write results/<profile>/manifest.json (docs/pipeline.md, "Manifest").

    make_manifest.py --profile NAME --description TEXT --runs-json JSON --claims config/claims.yaml -o M

--runs-json is the run list of workflow/scripts/runs.py (Plan.manifest_runs). Added here:
the repository commit at the time of writing (`commit`, with `dirty` when the checkout has
uncommitted changes), the claim thresholds from config/claims.yaml (`claims`), and per run
what the result file says: the engine commit, the specimen's particle count and porosity
after consolidation, and the median inertial number over the shear (`inertial_number`).

The same manifest without the HDF5 results, from a plan and a profile's committed reference
data (docs/reference_data.md, "Accumulating a profile across sessions"): manifest_from_data,
through the same build_manifest, with the per-run numbers from the committed summaries.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

import yaml

from wfio import write_text_atomic


def git(*args: str, cwd=None) -> str | None:
    try:
        return subprocess.run(["git", *args], check=True, capture_output=True, text=True, cwd=cwd).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None


def repo_state(cwd=None) -> tuple[str, bool | None]:
    """The manifest's `commit` and `dirty`: the checkout's HEAD and whether tracked files differ from it."""
    commit = git("rev-parse", "HEAD", cwd=cwd) or "unknown"
    status = git("status", "--porcelain", "--untracked-files=no", cwd=cwd)
    return commit, bool(status) if status is not None else None


def result_info(path: str) -> dict:
    """What the manifest reports from a result file (empty if it cannot be read)."""
    try:
        import h5py
        import numpy as np
    except ImportError:
        return {}
    out: dict = {}
    try:
        with h5py.File(path, "r") as f:
            c = f.attrs.get("crushbox_git_commit")
            out["engine_commit"] = c.decode() if isinstance(c, bytes) else (str(c) if c is not None else None)
            if "consolidation" in f:
                a = f["consolidation"].attrs
                if "particles" in a:
                    out["particles"] = int(a["particles"])
                if "porosity" in a:
                    out["porosity"] = float(a["porosity"])
            if "series" in f and "inertial_number" in f["series"]:
                i = np.asarray(f["series"]["inertial_number"][:], dtype=float)
                i = i[np.isfinite(i)]
                out["inertial_number"] = float(np.median(i)) if i.size else None
    except OSError as e:
        print(f"make_manifest: {path}: {e}", file=sys.stderr)
    return out


def summary_info(summary: dict, engine_commit: str | None) -> dict:
    """What result_info reports, from a run's summary (analysis/summarise.py reads the same
    consolidation attributes and takes the median of the same finite inertial numbers) and its
    reference record's engine commit (the result's crushbox_git_commit)."""
    out: dict = {"engine_commit": engine_commit}
    cons = summary.get("consolidation") or {}
    for key in ("particles", "porosity"):
        if key in cons:
            out[key] = cons[key]
    if "inertial_number" in summary:
        out["inertial_number"] = (summary["inertial_number"] or {}).get("median")
    return out


def build_manifest(profile: str, description: str, rate_evidence: str, runs: list[dict], claims: dict,
                   info: dict[str, dict], commit: str, dirty: bool | None) -> dict:
    """The manifest of docs/pipeline.md: `runs` as Plan.manifest_runs gives them (through JSON
    with sorted keys, as the rule passes them), each updated with info[its result]."""
    for r in runs:
        r.update(info.get(r["result"], {}))
    return {
        "profile": profile,
        "commit": commit,
        "dirty": dirty,
        "description": description,
        "rate_evidence": rate_evidence or None,
        "seeds": sorted({r["seed"] for r in runs}),
        "claims": claims,
        "runs": runs,
    }


def manifest_text(manifest: dict) -> str:
    return json.dumps(manifest, indent=1) + "\n"


def load_claims(path) -> dict:
    with open(path) as f:
        return yaml.safe_load(f) or {}


def manifest_from_data(plan, ref_dir, claims_path, commit: str, dirty: bool | None) -> dict:
    """The manifest the workflow's manifest rule writes for `plan` (workflow/rules/analysis.smk:
    the profile's description and rate.evidence, Plan.manifest_runs, config/claims.yaml), with
    the per-run numbers from ref_dir/runs/<run>/{summary,digest}.json instead of the HDF5
    results. ValueError naming the file and the key when a run's files are missing or broken."""
    ref_dir = Path(ref_dir)
    cfg = plan.config
    runs = json.loads(json.dumps(plan.manifest_runs(), sort_keys=True))
    info: dict[str, dict] = {}
    for r in runs:
        if r["result"] in info:
            continue
        d = ref_dir / "runs" / (r["alias_of"] or r["name"])
        try:
            summary = json.loads((d / "summary.json").read_text(encoding="utf-8"))
            record = json.loads((d / "digest.json").read_text(encoding="utf-8"))
        except (OSError, ValueError) as e:
            raise ValueError(f"{d}: run {r['name']}: {e}") from None
        if not isinstance(summary, dict):
            raise ValueError(f"{d / 'summary.json'}: not a run summary (a JSON object)")
        try:
            engine_commit = record["run"]["engine_commit"]
        except (KeyError, TypeError):
            raise ValueError(f"{d / 'digest.json'}: key run.engine_commit: missing") from None
        info[r["result"]] = summary_info(summary, engine_commit)
    return build_manifest(cfg["profile"], cfg.get("description", ""), (cfg.get("rate") or {}).get("evidence", ""),
                          runs, load_claims(claims_path), info, commit, dirty)


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--profile", required=True)
    ap.add_argument("--description", default="")
    ap.add_argument("--rate-evidence", default="",
                    help="where the protocol's rate test is, for a profile without rate runs (rate.evidence)")
    ap.add_argument("--runs-json", required=True)
    ap.add_argument("--claims", required=True, help="config/claims.yaml (thresholds)")
    ap.add_argument("-o", "--output", required=True)
    return ap


def main(argv=None) -> int:
    a = build_parser().parse_args(argv)

    runs = json.loads(a.runs_json)
    info: dict[str, dict] = {}
    for r in runs:
        if r["result"] not in info:
            info[r["result"]] = result_info(r["result"]) if os.path.exists(r["result"]) else {}
    commit, dirty = repo_state()
    manifest = build_manifest(a.profile, a.description, a.rate_evidence, runs, load_claims(a.claims), info,
                              commit, dirty)
    write_text_atomic(a.output, manifest_text(manifest))
    return 0


if __name__ == "__main__":
    sys.exit(main())
