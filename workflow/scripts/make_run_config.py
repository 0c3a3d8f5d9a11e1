#!/usr/bin/python3
"""Write one engine run config (YAML, keys of docs/shear.md) from the workflow's plan.

    make_run_config.py --json '{"seed": 1, ...}' [--header TEXT] -o RUN.yaml

The Snakefile computes the config (workflow/scripts/runs.py) and passes it as JSON, so the
file changes exactly when the profile changes this run's config. Written atomically.
"""
from __future__ import annotations

import argparse
import json
import sys

import yaml

from wfio import write_text_atomic


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", required=True, help="the engine run config as a JSON object")
    ap.add_argument("--header", default="", help="comment line at the top of the file")
    ap.add_argument("-o", "--output", required=True)
    a = ap.parse_args(argv)
    cfg = json.loads(a.json)
    if not isinstance(cfg, dict):
        print("make_run_config: --json must be an object", file=sys.stderr)
        return 2
    text = ""
    if a.header:
        text += f"# {a.header}\n"
    text += "# Written by the workflow (workflow/scripts/make_run_config.py); keys: docs/shear.md.\n"
    text += yaml.safe_dump(cfg, sort_keys=False, default_flow_style=None, width=100)
    write_text_atomic(a.output, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
