#!/usr/bin/python3
"""Write workflow/schemas/engine_keys.json: every key an engine run config may hold, as the
engine itself resolves it, so that the dry run can refuse a misspelt key under `run:`.

    engine_keys.py [--engine build/engine/crushbox] [-o workflow/schemas/engine_keys.json] [--check]

`crushbox config` writes a run config with every key resolved (docs/shear.md), so the keys
of its output for a default config, and for one with a sieve table (specimen.gradation
replaces specimen.diameter_mm), are all the keys there are. The file holds them as a tree:
a mapping per section, null for a value, a one-element list for a list of mappings. It is
checked in so that the dry run needs no built engine; --check exits 1 when it is out of
date (tests/workflow/test_engine_keys.py runs it).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)

from wfio import write_or_check  # noqa: E402

DEFAULT_OUT = os.path.join(REPO, "workflow", "schemas", "engine_keys.json")
PROBES = {
    "defaults": "seed: 1\n",
    "gradation": "seed: 1\nspecimen:\n  gradation:\n    - {size_mm: 4, percent_passing: 0}\n"
                 "    - {size_mm: 6, percent_passing: 100}\n",
}


def key_tree(value):
    if isinstance(value, dict):
        return {k: key_tree(v) for k, v in value.items()}
    if isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
        return [key_tree(value[0])]
    return None


def merge(a, b):
    if isinstance(a, dict) and isinstance(b, dict):
        out = dict(a)
        for k, v in b.items():
            out[k] = merge(out[k], v) if k in out else v
        return out
    return a if a is not None else b


def render(engine: str) -> str:
    tree = None
    with tempfile.TemporaryDirectory() as tmp:
        for name, text in PROBES.items():
            path = os.path.join(tmp, f"{name}.yaml")
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)
            p = subprocess.run([engine, "config", path], capture_output=True, text=True)
            if p.returncode != 0:
                raise SystemExit(f"engine_keys: crushbox config {name}: {p.stderr.strip()}")
            t = key_tree(json.loads(p.stdout))
            tree = t if tree is None else merge(tree, t)
    return json.dumps(tree, indent=1) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--engine", default=os.environ.get("CRUSHBOX_ENGINE",
                                                       os.path.join(REPO, "build", "engine", "crushbox")))
    ap.add_argument("-o", "--output", default=DEFAULT_OUT)
    ap.add_argument("--check", action="store_true", help="exit 1 if the file is out of date")
    a = ap.parse_args(argv)
    if not os.access(a.engine, os.X_OK):
        print(f"engine_keys: engine not found: {a.engine} (build it, or pass --engine)", file=sys.stderr)
        return 2
    text = render(a.engine)
    return write_or_check(a.output, text, a.check, "engine_keys")


if __name__ == "__main__":
    sys.exit(main())
