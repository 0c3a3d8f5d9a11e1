#!/usr/bin/python3
"""Write results/<profile>/parameters.md: every engine parameter of every run of a profile.

    make_parameters.py --profile NAME --runs-json JSON --docs docs/shear.md -o parameters.md

Values come from the resolved configs the engine stores in each result file (root attribute
`config`, JSON, every key with the value it ran with), so the table cannot drift from what
ran. Unit, default and source/why come from the key tables of docs/shear.md ("### section"
headings, columns named by the header row `| key | unit | default | range | source, why |`;
the tables are generated from the engine's key table by docs_keys.py).
"""
from __future__ import annotations

import argparse
import json
import os
import re
import sys
from collections import OrderedDict

from wfio import write_text_atomic

KEY_RE = re.compile(r"`([A-Za-z0-9_]+)`")


def parse_docs(path: str) -> dict[str, dict]:
    """{dotted key: {unit, default, source}} from the markdown key tables."""
    out: dict[str, dict] = {}
    section = None
    in_keys = False
    cols: dict[str, int] = {}
    with open(path, encoding="utf-8") as f:
        for line in f:
            if line.startswith("## "):
                in_keys = line.strip().lower().startswith("## config keys")
                section = None
                continue
            if not in_keys:
                continue
            if line.startswith("### "):
                name = line[4:].strip().split()[0]
                section = None if name == "top" else name
                continue
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if len(cells) < 4 or not line.lstrip().startswith("|") or set(cells[0]) <= set("-: "):
                continue
            if cells[0] == "key":  # the header names the columns (the generated tables add `range`)
                cols = {name: k for k, name in enumerate(cells)}
                continue
            keys = KEY_RE.findall(cells[0])
            src = cols.get("source, why", 3)
            for k in keys:
                dotted = f"{section}.{k}" if section else k
                out[dotted] = {"unit": cells[cols.get("unit", 1)], "default": cells[cols.get("default", 2)],
                               "source": " | ".join(cells[src:])}
    return out


def flatten(cfg: dict, prefix: str = "") -> dict[str, object]:
    out: dict[str, object] = {}
    for k, v in cfg.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict) and v:
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


def read_config(path: str) -> dict | None:
    import h5py
    try:
        with h5py.File(path, "r") as f:
            c = f.attrs.get("config")
    except OSError as e:
        print(f"make_parameters: {path}: {e}", file=sys.stderr)
        return None
    if c is None:
        return None
    return json.loads(c.decode() if isinstance(c, bytes) else str(c))


def fmt(v) -> str:
    if isinstance(v, (list, dict)):
        s = json.dumps(v, separators=(", ", ": "))
    elif isinstance(v, bool):
        s = "true" if v else "false"
    elif isinstance(v, float):
        s = f"{v:.6g}"
    else:
        s = str(v)
    return s.replace("|", "\\|")


def cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def source_tag(source: str) -> str:
    m = re.match(r"\s*\*{0,2}\[([A-Za-z]+)", source)
    return m.group(1) if m else ""


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--profile", required=True)
    ap.add_argument("--runs-json", required=True)
    ap.add_argument("--docs", action="append", required=True, help="markdown file with key tables")
    ap.add_argument("-o", "--output", required=True)
    a = ap.parse_args(argv)

    docs: dict[str, dict] = {}
    for d in a.docs:
        docs.update(parse_docs(d))
    runs = [r for r in json.loads(a.runs_json) if not r.get("alias_of")]
    lines = table(a.profile, runs, docs)
    write_text_atomic(a.output, "\n".join(lines) + "\n")
    return 0


def table(profile: str, runs: list[dict], docs: dict[str, dict], read_cfg=None,
          intro: str | None = None) -> list[str]:
    """The markdown lines. runs: [{name, result}]; read_cfg(run) gives the resolved config
    (default: the `config` attribute of the run's result file)."""
    if read_cfg is None:
        def read_cfg(r):
            return read_config(r["result"]) if os.path.exists(r["result"]) else None

    # key -> value (as text) -> [run names]; per-run keys (seed, description) summarised.
    values: "OrderedDict[str, OrderedDict[str, list[str]]]" = OrderedDict()
    missing = []
    for r in runs:
        cfg = read_cfg(r)
        if cfg is None:
            missing.append(r["name"])
            continue
        for k, v in flatten(cfg).items():
            values.setdefault(k, OrderedDict()).setdefault(fmt(v), []).append(r["name"])
    read = len(runs) - len(missing)

    if intro is None:
        intro = (f"Every engine parameter of the {read} shear runs of this profile, read from the resolved "
                 "config each result file stores (root attribute `config`); unit, default and source from "
                 "docs/shear.md. Source tags: **[paper]** the paper, **[SPEC]** decided in docs/spec.md §2, "
                 "**[decided]** decided by this project (reason given). Generated by "
                 "workflow/scripts/make_parameters.py; do not edit.")
    lines = [
        f"# Parameters of the `{profile}` profile",
        "",
        intro.format(read=read),
        "",
        "| key | value | unit | default | source | runs |",
        "|---|---|---|---|---|---|",
    ]
    per_run = {"description"}
    for k, by_value in values.items():
        d = docs.get(k, {})
        if k in per_run:
            vals, who = "(per run)", f"all {read}"
        elif len(by_value) == 1:
            vals, who = f"`{next(iter(by_value))}`", f"all {read}"
        else:
            parts = []
            for v, names in by_value.items():
                shown = ", ".join(names[:3]) + (f", … ({len(names)})" if len(names) > 3 else "")
                parts.append(f"`{v}`: {shown}")
            vals, who = "<br>".join(parts), "varies"
        lines.append(f"| `{k}` | {vals} | {cell(d.get('unit', ''))} | {cell(d.get('default', ''))} | "
                     f"{cell(d.get('source', 'not in docs/shear.md'))} | {who} |")
    tags = {}
    for k in values:
        t = source_tag(docs.get(k, {}).get("source", ""))
        tags[t or "undocumented"] = tags.get(t or "undocumented", 0) + 1
    lines += ["", "Keys by source: " + ", ".join(f"{t} {n}" for t, n in sorted(tags.items())) + "."]
    if missing:
        lines += ["", f"Result files without a readable config: {', '.join(missing)}."]
    return lines


if __name__ == "__main__":
    sys.exit(main())
