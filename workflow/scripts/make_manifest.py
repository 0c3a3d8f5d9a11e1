#!/usr/bin/python3
"""Write results/<profile>/manifest.json (docs/pipeline.md, "Manifest").

    make_manifest.py --profile NAME --description TEXT --runs-json JSON --claims config/claims.yaml -o M

--runs-json is the run list of workflow/scripts/runs.py (Plan.manifest_runs). Added here:
the repository commit at the time of writing (`commit`, with `dirty` when the checkout has
uncommitted changes), the claim thresholds from config/claims.yaml (`claims`), and per run
what the result file says: the engine commit, the specimen's particle count and porosity
after consolidation, and the median inertial number over the shear (`inertial_number`).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

import yaml

from wfio import write_text_atomic


def git(*args: str) -> str | None:
    try:
        return subprocess.run(["git", *args], check=True, capture_output=True, text=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None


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
    with open(a.claims) as f:
        claims = yaml.safe_load(f) or {}
    info: dict[str, dict] = {}
    for r in runs:
        if r["result"] not in info:
            info[r["result"]] = result_info(r["result"]) if os.path.exists(r["result"]) else {}
        r.update(info[r["result"]])

    commit = git("rev-parse", "HEAD") or "unknown"
    status = git("status", "--porcelain", "--untracked-files=no")
    manifest = {
        "profile": a.profile,
        "commit": commit,
        "dirty": bool(status) if status is not None else None,
        "description": a.description,
        "rate_evidence": a.rate_evidence or None,
        "seeds": sorted({r["seed"] for r in runs}),
        "claims": claims,
        "runs": runs,
    }
    write_text_atomic(a.output, json.dumps(manifest, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
