#!/usr/bin/python3
"""The README's trust table, generated from the claims checker's output (claims.json).

    trust_table.py --claims claims.json [--departures config/departures.yaml] [--out FILE]
    trust_table.py --claims claims.json --check README.md
    trust_table.py --claims claims.json --update README.md

One row per claim (C1–C14, every one exactly once): the claim (id and a few words), its
verdict, our headline number beside the paper's (claims.json `ours`, `paper`), the margin of
the deciding comparison in standard errors, and the departures of the default profile from
the paper that could flip it (config/departures.yaml, one entry per row of docs/protocol.md
section 5's table, each with the claims it touches and whether a sensitivity run has judged
it; none has yet).

**The margin, in standard errors (se).** Each comparison of the checker is a signed
statistic, positive when the claim holds, with its ensemble mean, its standard error, a
resolution margin m and, for a two-sided statement, a band (lo, hi)
(analysis/claims/verdict.py). Its distance from the line that decides it, in se:
- towards a pass: z_pass = (mean − m)/se; for a band, min(mean − lo − m, hi − m − mean)/se;
- towards a fail: z_fail = (mean + m)/se; for a band, −max(lo − m − mean, mean − hi − m)/se
  (negative once the mean is past the fail line).
Which comparison decides, by the claim's verdict (gated comparisons left out):
- **pass**: the weakest passing statement (reversal checks cannot pass a claim, so they are
  left out): the one with the largest p_pass, the smallest z_pass among equals; its z_pass;
- **fail**: the failing comparison with the smallest p_fail (Holm's first rejection, the one
  that decides the fail); its z_fail, negative;
- **inconclusive**: the inconclusive comparison closest to deciding either way, by the smaller
  of p_pass/α (statements only) and p_fail/(its Holm level, else α); its z towards that side,
  marked "to pass" or "to fail";
- **not evaluable**: "–" (the verdict column says why).
The number's form follows the comparison's method: a t-test (or a configured fallback
scatter) prints z with one decimal and its sign (a typographic minus, −); a sign test
(censored seeds) prints "k/n seeds (sign test)", k the seeds on the deciding side of the
margin; a bounded t-test prints z on its t-test side and the sign count on the other; an exact
comparison (identical on every seed) prints "exact"; one seed without a configured scatter
prints "one seed, no scatter".

Output: a provenance line and the table, as markdown. --out writes it atomically (else it goes
to standard output). --check FILE compares the text between the markers
`<!-- trust-table:begin -->` and `<!-- trust-table:end -->` in FILE with what this would write:
exit 0 the same, 1 different (stale). --update FILE rewrites that text in place (atomically).
Bad input (an unreadable or malformed claims.json or departures file, claim ids other than
C1–C14 once each, markers missing or repeated): a message naming the file, exit 2.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys

import yaml

from wfio import write_text_atomic, write_text_or_stdout

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DEPARTURES = os.path.join(REPO, "config", "departures.yaml")
BEGIN, END = "<!-- trust-table:begin -->", "<!-- trust-table:end -->"
IDS = [f"C{i}" for i in range(1, 15)]
NOT_JUDGED = "not yet judged"
# A few words per claim (docs/claims.md has the operational definitions).
SHORT = {
    "C1": "crushes grow with displacement and stress",
    "C2": "fewer crushes for stronger particles",
    "C3": "> 90 % uncrushed for q0 > 4.5 MPa",
    "C4": "weakest group: almost all crushed, ~20 % twice",
    "C5": "curves coincide, separate where crushing starts",
    "C6": "lower peak for smaller q0",
    "C7": "crushing starts near the peak",
    "C8": "crushing starts earlier at higher stress",
    "C9": "envelope bends more for weaker particles",
    "C10": "all contract, more for weaker and higher σ",
    "C11": "Δh similar for q0 = 5.5, spread for 3.0 MPa",
    "C12": "anisotropy falls, less with crushing",
    "C13": "larger forces for stronger particles",
    "C14": "crushes along the diagonals and the shear plane",
}


class BadInput(Exception):
    """Input this script cannot use: the message names the file."""


# ---------------------------------------------------------------- the margin

def z_pass(c: dict) -> float:
    m, mean, se, band = c.get("margin") or 0.0, c["mean"], c["se"], c.get("band")
    d = min(mean - band[0] - m, band[1] - m - mean) if band is not None else mean - m
    return d / se


def z_fail(c: dict) -> float:
    m, mean, se, band = c.get("margin") or 0.0, c["mean"], c["se"], c.get("band")
    d = max(band[0] - m - mean, mean - band[1] - m) if band is not None else -m - mean
    return -d / se


def sign_count(c: dict, side: str) -> str:
    """The seeds the checker counted on `side` (claims.json `sides`, verdict.py `_side`)."""
    sides = list((c.get("sides") or {}).values())
    if not sides:
        return "sign test"
    k = sum(1 for s in sides if (s == 1 if side == "pass" else s < 0))
    return f"{k}/{len(sides)} seeds (sign test)"


def margin_text(c: dict, side: str) -> str:
    """The deciding comparison's distance from its line on `side` ("pass" or "fail")."""
    method = c.get("method")
    has_se = isinstance(c.get("se"), (int, float)) and c["se"] > 0 and c.get("mean") is not None
    if method == "exact":
        return "exact"
    if method == "sign test":
        return sign_count(c, side)
    if method == "bounded t-test":
        t_side = "pass" if "for the pass side" in str(c.get("sd_source", "")) else "fail"
        if side != t_side or not has_se:
            return sign_count(c, side)
    if method in ("t-test", "bounded t-test", "fallback") and has_se:
        z = z_pass(c) if side == "pass" else z_fail(c)
        return f"{z:+.1f}".replace("-", "−") + (" (configured sd)" if method == "fallback" else "")
    return "one seed, no scatter"


def _p(c: dict, key: str) -> float:
    v = c.get(key)
    return float(v) if isinstance(v, (int, float)) else 1.0


def deciding(claim: dict, alpha: float) -> tuple[dict, str] | None:
    """The comparison that decides the claim's verdict and the side it decides on, or None."""
    comps = [c for p in claim.get("parts") or [] for c in p.get("comparisons") or []
             if not c.get("gated") and c.get("mean") is not None]
    v = claim.get("verdict")
    if v == "pass":
        cands = [c for c in comps if c.get("verdict") == "pass" and not c.get("only_fails")]
        if not cands:
            return None
        key = (lambda c: (-_p(c, "p_pass"), z_pass(c) if c.get("se") else math.inf))
        return min(cands, key=key), "pass"
    if v == "fail":
        cands = [c for c in comps if c.get("verdict") == "fail"]
        return (min(cands, key=lambda c: _p(c, "p_fail")), "fail") if cands else None
    if v == "inconclusive":
        best = None
        for c in comps:
            if c.get("verdict") != "inconclusive":
                continue
            r_pass = math.inf if c.get("only_fails") else _p(c, "p_pass") / alpha
            level = c.get("fail_level") if isinstance(c.get("fail_level"), (int, float)) else alpha
            r_fail = _p(c, "p_fail") / level
            r, side = (r_pass, "pass") if r_pass <= r_fail else (r_fail, "fail")
            if best is None or r < best[0]:
                best = (r, c, side)
        return (best[1], best[2]) if best else None
    return None


def margin_cell(claim: dict, alpha: float) -> str:
    d = deciding(claim, alpha)
    if d is None:
        return "–"
    c, side = d
    text = margin_text(c, side)
    return text + (f" (to {side})" if claim.get("verdict") == "inconclusive" else "")


# ---------------------------------------------------------------- the departures

def load_departures(path: str) -> list[dict]:
    try:
        with open(path, encoding="utf-8") as f:
            d = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as e:
        raise BadInput(f"{path}: {e}")
    deps = d.get("departures") if isinstance(d, dict) else None
    if not isinstance(deps, list) or not deps:
        raise BadInput(f"{path}: no `departures` list")
    for i, e in enumerate(deps):
        where = f"{path}: departures[{i}]"
        if not isinstance(e, dict) or not isinstance(e.get("name"), str) or not e["name"]:
            raise BadInput(f"{where}: needs a `name`")
        claims = e.get("claims")
        if claims == "all":
            e["claims"] = list(IDS)
        elif not isinstance(claims, list) or any(c not in IDS for c in claims):
            raise BadInput(f"{where} ({e['name']}): `claims` must be `all` or a list of C1–C14, not {claims!r}")
        judged = e.get("judged") or {}
        if not isinstance(judged, dict) or any(c not in IDS for c in judged):
            raise BadInput(f"{where} ({e['name']}): `judged` must map claim ids to text")
    return deps


def departures_cell(cid: str, deps: list[dict]) -> str:
    by_status: dict[str, list[str]] = {}
    for e in deps:
        if cid in e["claims"]:
            status = (e.get("judged") or {}).get(cid) or e.get("status") or NOT_JUDGED
            by_status.setdefault(str(status), []).append(e["name"])
    if not by_status:
        return "–"
    return "; ".join(f"{', '.join(names)} ({status})" for status, names in by_status.items())


# ---------------------------------------------------------------- the table

def _cell(text) -> str:
    return str(text).replace("|", "/").replace("\n", " ").strip() or "–"


def load_claims(path: str) -> dict:
    try:
        with open(path, encoding="utf-8") as f:
            report = json.load(f)
    except (OSError, ValueError) as e:
        raise BadInput(f"{path}: {e}")
    claims = report.get("claims") if isinstance(report, dict) else None
    if not isinstance(claims, list):
        raise BadInput(f"{path}: no `claims` list")
    ids = [c.get("id") if isinstance(c, dict) else None for c in claims]
    if sorted(ids, key=str) != sorted(IDS, key=str):
        raise BadInput(f"{path}: the claims must be C1–C14, each once; found {ids}")
    for c in claims:
        if c.get("verdict") not in ("pass", "fail", "inconclusive", "not evaluable"):
            raise BadInput(f"{path}: {c['id']}: verdict {c.get('verdict')!r}")
        for p in c.get("parts") or []:
            for k in p.get("comparisons") or []:
                m = k.get("mean")
                if m is not None and not isinstance(m, (int, float)):
                    raise BadInput(f"{path}: {c['id']}: a comparison's mean is {m!r}")
    return report


def render(report: dict, deps: list[dict]) -> str:
    alpha = float((report.get("ensemble") or {}).get("alpha")
                  or ((report.get("config") or {}).get("ensemble") or {}).get("alpha") or 0.025)
    commit = str(report.get("commit") or "–")[:7]
    counts = report.get("counts") or {}
    head = ", ".join(f"{n} {v}" for v, n in counts.items())
    lines = [f"*Profile `{report.get('profile', '–')}`, commit {commit}: {head}. Margin: how many "
             "standard errors the deciding comparison clears its line by (+: towards pass); "
             "workflow/scripts/trust_table.py.*", "",
             "| claim | verdict | ours | paper | margin [se] | departures that could flip it |",
             "|---|---|---|---|---|---|"]
    by_id = {c["id"]: c for c in report["claims"]}
    for cid in IDS:
        c = by_id[cid]
        verdict = f"**{c['verdict']}**"
        if c["verdict"] == "not evaluable" and c.get("ungated"):
            verdict += f" (run checks; without them {c['ungated']})"
        lines.append(f"| {cid}: {SHORT.get(cid) or _cell(c.get('claim'))} | {verdict} | {_cell(c.get('ours'))} | "
                     f"{_cell(c.get('paper'))} | {margin_cell(c, alpha)} | {departures_cell(cid, deps)} |")
    return "\n".join(lines) + "\n"


def between_markers(path: str) -> tuple[str, int, int]:
    """(file text, start and end offsets of the text between the markers)."""
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise BadInput(f"{path}: {e}")
    if text.count(BEGIN) != 1 or text.count(END) != 1 or text.index(BEGIN) > text.index(END):
        raise BadInput(f"{path}: needs one `{BEGIN}` line and one `{END}` line after it")
    return text, text.index(BEGIN) + len(BEGIN), text.index(END)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="The README's trust table from claims.json.")
    ap.add_argument("--claims", required=True, help="the claims checker's claims.json")
    ap.add_argument("--departures", default=DEPARTURES, help="departures and the claims they touch")
    out = ap.add_mutually_exclusive_group()
    out.add_argument("--out", help="write the table here (atomically); default: standard output")
    out.add_argument("--check", metavar="FILE", help="exit 1 if FILE's table (between the markers) differs")
    out.add_argument("--update", metavar="FILE", help="rewrite FILE's table between the markers")
    a = ap.parse_args(argv)
    try:
        table = render(load_claims(a.claims), load_departures(a.departures))
        if a.check or a.update:
            text, i, j = between_markers(a.check or a.update)
            if a.check:
                if text[i:j].strip("\n") != table.strip("\n"):
                    print(f"trust_table: {a.check}: the trust table is stale; regenerate with "
                          f"/usr/bin/python3 workflow/scripts/trust_table.py --claims {a.claims} --update {a.check}",
                          file=sys.stderr)
                    return 1
                return 0
            write_text_atomic(a.update, text[:i] + "\n" + table + text[j:])
            return 0
    except BadInput as e:
        print(f"trust_table: {e}", file=sys.stderr)
        return 2
    write_text_or_stdout(a.out, table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
