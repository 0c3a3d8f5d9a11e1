#!/usr/bin/python3
"""Write the key tables of docs/shear.md ("## Config keys") from the engine's key table.

    docs_keys.py [--engine build/engine/crushbox] [--docs docs/shear.md] [--check]

Each key of a shear run config is declared once, in the key table of
engine/src/crushbox/io/shear_config.cpp; `crushbox keys` lists it (unit, default, range,
source tag, doc). This script replaces every block between `<!-- keys: SECTION -->` and
`<!-- /keys -->` in docs/shear.md with that section's table; the prose around the blocks
is hand-written. --check exits 1 when the page is out of date
(tests/workflow/test_engine_keys.py runs it).
"""
from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)

from wfio import write_or_check  # noqa: E402

BLOCK_RE = re.compile(r"<!-- keys: (?P<section>[a-z_]*) -->\n.*?<!-- /keys -->", re.S)
TOP = "top"  # the marker's name for the top-level keys


def engine_keys(engine: str) -> list[dict]:
    """The sections of `crushbox keys`: [{section, title, keys: [...], retired?}]."""
    p = subprocess.run([engine, "keys"], capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(f"crushbox keys failed: {p.stderr.strip()}")
    return json.loads(p.stdout)


def cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def source_text(key: dict) -> str:
    """`[tag] doc`, the form make_parameters.py reads."""
    return f"{key['source']} {key['doc']}".strip()


def section_table(sec: dict) -> list[str]:
    name = sec["section"] or "top level"
    heading = f"### {name}" + (f" {sec['title']}" if sec["title"] and sec["section"] else "")
    lines = [heading, "| key | unit | default | range | source, why |", "|---|---|---|---|---|"]
    for k in sec["keys"]:
        default = k["default"]
        lines.append(f"| `{k['name']}` | {cell(k['unit'])} | {cell(default)} | {cell(k['range'] or '–')} | "
                     f"{cell(source_text(k))} |")
    for r in sec.get("retired", []):
        lines.append(f"| ~~`{r['name']}`~~ | | | refused | no longer a key: {cell(r['hint'])} |")
    return lines


def key_docs(sections: list[dict]) -> dict[str, dict]:
    """{dotted key: {unit, default, source}}, as make_parameters.parse_docs reads the tables."""
    return {k["key"]: {"unit": k["unit"], "default": k["default"], "source": source_text(k)}
            for s in sections for k in s["keys"]}


def render(docs_text: str, sections: list[dict]) -> str:
    by_name = {(s["section"] or TOP): s for s in sections}
    seen = set()

    def replace(m: re.Match) -> str:
        name = m.group("section")
        if name not in by_name:
            raise SystemExit(f"docs_keys: docs/shear.md has a block for {name!r}, which the engine does not know")
        seen.add(name)
        body = "\n".join(section_table(by_name[name]))
        return f"<!-- keys: {name} -->\n{body}\n<!-- /keys -->"

    text = BLOCK_RE.sub(replace, docs_text)
    missing = [n for n in by_name if n not in seen]
    if missing:
        raise SystemExit(f"docs_keys: docs/shear.md has no `<!-- keys: NAME -->` block for {', '.join(missing)}")
    return text


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--engine", default=os.environ.get("CRUSHBOX_ENGINE",
                                                       os.path.join(REPO, "build", "engine", "crushbox")))
    ap.add_argument("--docs", default=os.path.join(REPO, "docs", "shear.md"))
    ap.add_argument("--check", action="store_true", help="exit 1 if the page is out of date")
    a = ap.parse_args(argv)
    if not os.access(a.engine, os.X_OK):
        print(f"docs_keys: engine not found: {a.engine} (build it, or pass --engine)", file=sys.stderr)
        return 2
    with open(a.docs, encoding="utf-8") as f:
        text = render(f.read(), engine_keys(a.engine))
    return write_or_check(a.docs, text, a.check, "docs_keys")


if __name__ == "__main__":
    sys.exit(main())
