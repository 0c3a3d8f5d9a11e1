#!/usr/bin/python3
"""Write workflow/schemas/engine_keys.json: every key an engine run config may hold, from
the engine's own key table, so that the dry run can refuse a misspelt key under `run:`.

    engine_keys.py [--engine build/engine/crushbox] [-o workflow/schemas/engine_keys.json] [--check]

`crushbox keys` lists every key of the table the engine's parser reads (each key declared
once, engine/src/crushbox/io/shear_config.cpp). The file holds them as a tree: a mapping per
section, null for a value, a one-element list of a mapping for a list of mappings
(specimen.gradation). It is checked in so that the dry run needs no built engine; --check
exits 1 when it is out of date (tests/workflow/test_engine_keys.py runs it).
"""
from __future__ import annotations

import argparse
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)

from docs_keys import engine_keys  # noqa: E402
from wfio import write_or_check  # noqa: E402

DEFAULT_OUT = os.path.join(REPO, "workflow", "schemas", "engine_keys.json")


def render(engine: str) -> str:
    tree: dict = {}
    for sec in engine_keys(engine):
        node = tree.setdefault(sec["section"], {}) if sec["section"] else tree
        for k in sec["keys"]:
            node[k["name"]] = [{c: None for c in k["columns"]}] if k.get("columns") else None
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
