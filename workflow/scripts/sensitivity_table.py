#!/usr/bin/python3
"""The sensitivity table of a profile: one row per claim (C1–C14), one column per sensitivity
alternative and one for the profile itself, each cell the claims checker's verdict on that
manifest (docs/sensitivity.md), and a last column saying whether the claim is robust.

    sensitivity_table.py --profile default --default results/default/claims.json \
        --alt-dir results/default/sensitivity [-o results/default/sensitivity.md] [--json T.json]
    sensitivity_table.py --profile default --default data/reference/default/claims.json \
        --alt-dir data/reference -o T.md            # from committed data, no engine

--alternatives (default config/profiles/sensitivity) holds the alternatives (the files whose
`profile` is --profile); --departures (default config/departures.yaml) the claims each
departure touches. An alternative's verdicts are read from ALT_DIR/NAME/claims.json, and which
cells it sheared from the manifest beside it (ALT_DIR/NAME/manifest.json, key `sensitivity`,
written by sensitivity_manifest.py); an alternative without a claims.json is "not run".

Marks on a verdict:
- ‡ the claim also read cells where the alternative would differ from the profile but which it
  did not shear (the profile's runs stand there): a verdict on a mixed matrix;
- = the claim read none of the alternative's runs: its inputs, so its verdict, are the profile's.

Robust column: "robust" when every alternative that touches the claim (its departure's claims
in config/departures.yaml, a reading's own list) gives the profile's verdict; otherwise the
departures whose alternative gives another verdict ("decided by ..."), or "open" while one of
them has not run. Alternatives that do not touch the claim by that list but change its verdict
are named after it.

Bad input (a claims.json that is not C1–C14 once each with a verdict, a manifest that is not
the alternative's, an alternative file or departures file this cannot use, no profile
claims.json): a message naming the file and the key, exit 2, nothing written.
"""
from __future__ import annotations

import argparse
import json
import os
import sys

import sensitivity as S
from trust_table import IDS, SHORT, BadInput, load_claims, load_departures
from wfio import write_text_atomic, write_text_or_stdout

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
NOT_RUN = "not run"


def _rel(path: str) -> str:
    """A path inside the repository as the repository names it."""
    a = os.path.abspath(path)
    return os.path.relpath(a, REPO) if a.startswith(REPO + os.sep) else path


def _cell(text) -> str:
    return str(text).replace("|", "/").replace("\n", " ").strip()


def verdict_text(c: dict) -> str:
    v = c["verdict"]
    if v == "not evaluable" and c.get("ungated") and c["ungated"] != "not evaluable":
        return f"{v} (run checks; without them {c['ungated']})"
    return v


def load_block(path: str, name: str) -> dict | None:
    """The `sensitivity` block of an alternative's manifest; None if there is no manifest."""
    if not os.path.exists(path):
        return None
    try:
        with open(path, encoding="utf-8") as f:
            m = json.load(f)
    except (OSError, ValueError) as e:
        raise BadInput(f"{path}: {e}")
    block = m.get("sensitivity") if isinstance(m, dict) else None
    if not isinstance(block, dict):
        raise BadInput(f"{path}: sensitivity: missing: not a sensitivity alternative's manifest")
    if block.get("alternative") != name:
        raise BadInput(f"{path}: sensitivity.alternative: {block.get('alternative')!r}, not {name!r} "
                       "(the folder names the alternative)")
    for k in ("cells_run", "cells_not_run"):
        if not isinstance(block.get(k), list):
            raise BadInput(f"{path}: sensitivity.{k}: needs a list of cells")
    return block


def mark(claim: dict, block: dict | None) -> str:
    if block is None:
        return ""
    read = set(claim.get("runs") or [])
    if not read:
        return ""
    if not read & set(block["cells_run"]):
        return " ="
    if read & set(block["cells_not_run"]):
        return " ‡"
    return ""


def build(profile: str, alternatives: str, departures: str, default: str, alt_dir: str) -> dict:
    deps = load_departures(departures)
    try:
        specs = S.ordered(S.discover(alternatives, profile), deps)
        touched = {s["name"]: S.touched_claims(s, deps) for s in specs}
    except S.BadAlternative as e:
        raise BadInput(str(e))
    if not os.path.exists(default):
        raise BadInput(f"{default}: the profile's claims.json is missing (the main job's, or its committed copy)")
    base = load_claims(default)
    base_by = {c["id"]: c for c in base["claims"]}
    cols = []
    for s in specs:
        cj = os.path.join(alt_dir, s["name"], "claims.json")
        col = {"name": s["name"], "label": s["label"], "departure": S.departure_name(s, deps),
               "claims": touched[s["name"]], "file": _rel(s["path"]), "claims_json": cj, "report": None, "block": None}
        if os.path.exists(cj):
            col["report"] = load_claims(cj)
            col["block"] = load_block(os.path.join(alt_dir, s["name"], "manifest.json"), s["name"])
        cols.append(col)
    rows = []
    for cid in IDS:
        b = base_by[cid]
        row = {"id": cid, "default": verdict_text(b), "cells": {}, "robust": ""}
        differs, missing, partial, extra = [], [], [], []
        for col in cols:
            if col["report"] is None:
                row["cells"][col["name"]] = NOT_RUN
                if cid in col["claims"]:
                    missing.append(col["departure"])
                continue
            c = next(x for x in col["report"]["claims"] if x["id"] == cid)
            m = mark(c, col["block"])
            row["cells"][col["name"]] = verdict_text(c) + m
            same = verdict_text(c) == verdict_text(b)
            if cid in col["claims"]:
                if not same:
                    differs.append(col["departure"])
                if m == " ‡":
                    partial.append(col["departure"])
            elif not same:
                extra.append(col["departure"])
        touching = [col for col in cols if cid in col["claims"]]
        if not touching:
            text = "no alternative touches it"
        elif differs:
            text = "decided by " + ", ".join(differs)
        elif missing:
            text = "open"
        else:
            text = "robust"
        if missing:
            text += "; not run: " + ", ".join(missing)
        if partial:
            text += "; on a mixed matrix: " + ", ".join(partial)
        if extra:
            text += "; also changed by " + ", ".join(extra) + " (not listed as touching it)"
        row["robust"] = text
        rows.append(row)
    return {"profile": profile, "default": {"claims_json": default, "commit": base.get("commit")},
            "columns": [{k: col[k] for k in ("name", "label", "departure", "claims", "file", "claims_json")}
                        | {"run": col["report"] is not None,
                           "commit": (col["report"] or {}).get("commit"),
                           "cells_run": (col["block"] or {}).get("cells_run"),
                           "cells_not_run": (col["block"] or {}).get("cells_not_run")} for col in cols],
            "rows": rows}


def render(t: dict) -> str:
    cols = t["columns"]
    L = [f"# Sensitivity of the claims: profile `{t['profile']}`", "",
         f"Each cell is the claims checker's verdict on one manifest: the profile's own (`{t['profile']}`), or "
         "an alternative's, which has the alternative's runs in place of the profile's in the cells it shears "
         "and the profile's runs elsewhere, so that every claim is judged on its whole matrix "
         "(docs/sensitivity.md). ‡: the claim also read cells where the alternative would differ but which it "
         "did not shear (a verdict on a mixed matrix). =: the claim read none of the alternative's runs (its "
         "verdict is the profile's by construction). **Robust**: every alternative that touches the claim "
         "(config/departures.yaml; a reading's own list) gives the profile's verdict.", "",
         "| claim | " + " | ".join([t["profile"]] + [c["label"] for c in cols]) + " | robust |",
         "|---|" + "---|" * (len(cols) + 2)]
    for r in t["rows"]:
        cells = [r["default"]] + [r["cells"][c["name"]] for c in cols]
        L.append(f"| {r['id']}: {SHORT[r['id']]} | " + " | ".join(_cell(x) for x in cells)
                 + f" | {_cell(r['robust'])} |")
    L += ["", "| column | undoes | touches | cells sheared | verdicts from |", "|---|---|---|---|---|",
          f"| {t['profile']} | – | – | – | {t['default']['claims_json']} "
          f"(commit {str(t['default']['commit'] or '–')[:7]}) |"]
    for c in cols:
        if not c["run"]:
            src, cells = f"{NOT_RUN} ({c['claims_json']} missing)", "–"
        else:
            src = f"{c['claims_json']} (commit {str(c['commit'] or '–')[:7]})"
            cells = "unknown (no manifest beside it)" if c["cells_run"] is None else ", ".join(c["cells_run"])
        L.append(f"| {c['label']} (`{c['name']}`, {c['file']}) | {c['departure']} | {', '.join(c['claims'])} | "
                 f"{_cell(cells)} | {_cell(src)} |")
    return "\n".join(L) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="The sensitivity table: verdicts of every alternative.")
    ap.add_argument("--profile", required=True, help="the profile whose alternatives are tabled")
    ap.add_argument("--alternatives", default=os.path.join(REPO, "config", "profiles", "sensitivity"))
    ap.add_argument("--departures", default=os.path.join(REPO, "config", "departures.yaml"))
    ap.add_argument("--default", required=True, help="the profile's own claims.json")
    ap.add_argument("--alt-dir", required=True, help="holds NAME/claims.json (and NAME/manifest.json) per alternative")
    ap.add_argument("-o", "--output", help="the table (markdown); default: standard output")
    ap.add_argument("--json", help="also the table as JSON")
    a = ap.parse_args(argv)
    try:
        t = build(a.profile, a.alternatives, a.departures, a.default, a.alt_dir)
        if not t["columns"]:
            raise BadInput(f"{a.alternatives}: no alternative names profile {a.profile!r} under `profile:`")
    except BadInput as e:
        print(f"sensitivity_table: {e}", file=sys.stderr)
        return 2
    text = render(t)
    if a.json:
        write_text_atomic(a.json, json.dumps(t, indent=1, ensure_ascii=False) + "\n")
    write_text_or_stdout(a.output, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
