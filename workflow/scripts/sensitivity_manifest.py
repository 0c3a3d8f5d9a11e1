#!/usr/bin/python3
"""Write a sensitivity alternative's manifest (docs/sensitivity.md).

    sensitivity_manifest.py --profile NAME --description TEXT --rate-evidence TEXT \
        --runs-json JSON --sensitivity-json JSON --claims config/claims.yaml -o M

The manifest of docs/pipeline.md, as make_manifest.py writes it (the same keys, the result
files read the same way), for the profile's matrix with the alternative's runs in place of
the profile's in the cells it shears (--runs-json: workflow/scripts/sensitivity.py
`Alternative.manifest_runs`), plus `sensitivity` (--sensitivity-json: `Alternative.block`):
the alternative, the departure it undoes, the claims that departure touches and which cells
are its runs, which are the profile's because the alternative is the same there, and which
are the profile's because it did not shear them. sensitivity_table.py reads that block.
Bad input (JSON that does not parse, a block without its keys): exit 2, nothing written.
"""
from __future__ import annotations

import argparse
import json
import os
import sys

import yaml

from make_manifest import git, result_info
from wfio import write_text_atomic

BLOCK_KEYS = ("alternative", "profile", "claims", "cells_run", "cells_unchanged", "cells_not_run")


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--profile", required=True, help="the manifest's profile: PROFILE/sensitivity/NAME")
    ap.add_argument("--description", default="")
    ap.add_argument("--rate-evidence", default="")
    ap.add_argument("--runs-json", required=True)
    ap.add_argument("--sensitivity-json", required=True)
    ap.add_argument("--claims", required=True, help="config/claims.yaml (thresholds)")
    ap.add_argument("-o", "--output", required=True)
    return ap


def main(argv=None) -> int:
    a = build_parser().parse_args(argv)
    try:
        runs = json.loads(a.runs_json)
        block = json.loads(a.sensitivity_json)
        with open(a.claims, encoding="utf-8") as f:
            claims = yaml.safe_load(f) or {}
    except (ValueError, OSError, yaml.YAMLError) as e:
        print(f"sensitivity_manifest: {a.output}: bad input: {e}", file=sys.stderr)
        return 2
    if not isinstance(runs, list) or not all(isinstance(r, dict) and "result" in r for r in runs):
        print(f"sensitivity_manifest: {a.output}: --runs-json: a list of runs, each with its `result`", file=sys.stderr)
        return 2
    missing = [k for k in BLOCK_KEYS if not isinstance(block, dict) or k not in block]
    if missing:
        print(f"sensitivity_manifest: {a.output}: --sensitivity-json lacks {', '.join(missing)}", file=sys.stderr)
        return 2
    info: dict[str, dict] = {}
    for r in runs:
        if r["result"] not in info:
            info[r["result"]] = result_info(r["result"]) if os.path.exists(r["result"]) else {}
        r.update(info[r["result"]])
    status = git("status", "--porcelain", "--untracked-files=no")
    manifest = {
        "profile": a.profile,
        "commit": git("rev-parse", "HEAD") or "unknown",
        "dirty": bool(status) if status is not None else None,
        "description": a.description,
        "rate_evidence": a.rate_evidence or None,
        "seeds": sorted({r["seed"] for r in runs}),
        "claims": claims,
        "runs": runs,
        "sensitivity": block,
    }
    write_text_atomic(a.output, json.dumps(manifest, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
