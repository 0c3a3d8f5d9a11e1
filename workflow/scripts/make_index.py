#!/usr/bin/python3
"""Write the static index page of a profile: results/<profile>/index.html.

    make_index.py --manifest M --figures-dir D --figures fig04_psd ... \
                  --claims-json claims.json --claims-md claims.md [--parameters parameters.md] \
                  [--needs-main-job NAME:REASON ...] [--note TEXT] -o index.html

One self-standing HTML file (inline CSS, no scripts, no network): the profile, commit,
seeds and shear velocities with inertial numbers (from the manifest), the claims table
(from claims.md, with a verdict count from claims.json), and every figure (PNG, link to the
PDF) with its caption (D/<name>.caption.md). Links are relative, so the page opens from disk
wherever the results folder is copied. Markdown is rendered by the small converter below
(headings, paragraphs, lists, tables, emphasis, code, links): no package needed.

--needs-main-job marks a figure that could not be drawn here (a page regenerated from the
committed reference data, workflow/scripts/fromdata.py: it needs the HDF5 results) with its
reason instead of calling it missing; --note adds a paragraph under the title.
"""
from __future__ import annotations

import argparse
import html
import json
import os
import re
import sys

from wfio import write_text_atomic

CSS = """
body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222;line-height:1.4}
h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:.8em 0;font-size:.9em}
td,th{border:1px solid #bbb;padding:.25em .5em;vertical-align:top;text-align:left}
th{background:#f0f0f0}code{background:#f4f4f4;padding:0 .2em}
figure{margin:1.5em 0;padding:1em;border:1px solid #ddd}figure img{max-width:100%}
.meta td:first-child{font-weight:bold}.missing{color:#a00}.needs{color:#735c00}
.pass{background:#e3f4e3}.fail{background:#f8e0e0}.ne{background:#f2f2f2}.inc{background:#fbf3d5}
nav a{margin-right:.8em}
table.grid td{vertical-align:middle}table.grid img{height:64px;margin:0 2px;border:1px solid #ccc}
table.grid td:last-child{white-space:nowrap}.small{font-weight:normal;font-size:.85em;color:#555}
table.grid .v{font-weight:bold;white-space:nowrap}.proto{background:#f7f7fb;padding:.5em;border:1px solid #dde}
"""

# ---------------------------------------------------------------- a small Markdown renderer


def inline(text: str) -> str:
    """Inline markdown -> HTML, escaping everything else."""
    out, pos = [], 0
    for m in re.finditer(r"`([^`]+)`", text):           # code spans are taken literally
        out.append(_emphasis(text[pos:m.start()]))
        out.append(f"<code>{html.escape(m.group(1))}</code>")
        pos = m.end()
    out.append(_emphasis(text[pos:]))
    return "".join(out)


def _emphasis(text: str) -> str:
    t = html.escape(text, quote=False)
    t = re.sub(r"!\[([^\]]*)\]\(([^)\s]+)\)", lambda m: f'<img alt="{m.group(1)}" src="{html.escape(m.group(2))}">', t)
    t = re.sub(r"\[([^\]]+)\]\(([^)\s]+)\)", lambda m: f'<a href="{html.escape(m.group(2))}">{m.group(1)}</a>', t)
    t = re.sub(r"\*\*(.+?)\*\*", r"<strong>\1</strong>", t)
    t = re.sub(r"(?<![\w*])\*(?!\s)(.+?)(?<!\s)\*(?![\w*])", r"<em>\1</em>", t)
    t = t.replace("&lt;br&gt;", "<br>")
    return t


def _cells(line: str) -> list[str]:
    s = line.strip()
    if s.startswith("|"):
        s = s[1:]
    if s.endswith("|") and not s.endswith("\\|"):
        s = s[:-1]
    return [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", s)]


def _is_rule(line: str) -> bool:
    return bool(re.fullmatch(r"\s*\|?\s*:?-{2,}:?\s*(\|\s*:?-{2,}:?\s*)*\|?\s*", line))


def markdown(text: str, verdict_classes: bool = False) -> str:
    lines = text.splitlines()
    out: list[str] = []
    i = 0
    while i < len(lines):
        line = lines[i]
        if not line.strip():
            i += 1
            continue
        m = re.match(r"(#{1,6})\s+(.*)", line)
        if m:
            level = min(len(m.group(1)) + 2, 6)           # page headings are h1/h2
            out.append(f"<h{level}>{inline(m.group(2))}</h{level}>")
            i += 1
            continue
        if line.lstrip().startswith("|") and i + 1 < len(lines) and _is_rule(lines[i + 1]):
            head = _cells(line)
            i += 2
            rows = []
            while i < len(lines) and lines[i].lstrip().startswith("|"):
                rows.append(_cells(lines[i]))
                i += 1
            t = ["<table><tr>" + "".join(f"<th>{inline(c)}</th>" for c in head) + "</tr>"]
            for r in rows:
                cls = _verdict_class(r) if verdict_classes else ""
                t.append(f"<tr{cls}>" + "".join(f"<td>{inline(c)}</td>" for c in r) + "</tr>")
            out.append("\n".join(t) + "</table>")
            continue
        if re.match(r"\s*([-*+]|\d+\.)\s+", line):
            ordered = bool(re.match(r"\s*\d+\.", line))
            items = []
            while i < len(lines) and lines[i].strip():
                mm = re.match(r"\s*([-*+]|\d+\.)\s+(.*)", lines[i])
                if mm:
                    items.append(mm.group(2))
                elif items:
                    items[-1] += " " + lines[i].strip()
                i += 1
            tag = "ol" if ordered else "ul"
            out.append(f"<{tag}>" + "".join(f"<li>{inline(x)}</li>" for x in items) + f"</{tag}>")
            continue
        if line.startswith("```"):
            i += 1
            block = []
            while i < len(lines) and not lines[i].startswith("```"):
                block.append(lines[i])
                i += 1
            i += 1
            out.append("<pre>" + html.escape("\n".join(block)) + "</pre>")
            continue
        para = []
        while i < len(lines) and lines[i].strip() and not re.match(r"(#{1,6}\s|\s*\||```)", lines[i]):
            para.append(lines[i].strip())
            i += 1
        if not para:                                      # a lone table-looking line
            para.append(lines[i].strip())
            i += 1
        out.append("<p>" + inline(" ".join(para)) + "</p>")
    return "\n".join(out)


def _verdict_class(row: list[str]) -> str:
    words = " ".join(row[:2]).lower()
    for pattern, cls in ((r"\bnot evaluable\b", "ne"), (r"\binconclusive\b", "inc"), (r"\bfail\b", "fail"),
                         (r"\bpass\b", "pass")):
        if re.search(pattern, words):
            return f' class="{cls}"'
    return ""


VERDICT_CLASS = {"pass": "pass", "fail": "fail", "inconclusive": "inc", "not evaluable": "ne"}


def verdict_grid(claims_json: str | None, figures_dir: str, rel, needs: dict[str, str] | None = None) -> str:
    """One row per claim from claims.json: verdict, our number beside the paper's, how many
    seeds agree, and thumbnails of the figures that decide it (linked to the figure below);
    a figure of `needs` (name: reason) is named with "needs the main job"."""
    needs = needs or {}
    try:
        with open(claims_json or "", encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, ValueError):
        return '<p class="missing">claims.json is missing.</p>'
    h = ['<table class="grid"><tr><th>claim</th><th>verdict</th><th>ours</th><th>paper</th>'
         '<th>seeds agree</th><th>figures</th></tr>']
    for e in data.get("claims", []):
        thumbs = []
        for name in e.get("figures", []):
            png = os.path.join(figures_dir, f"{name}.png")
            if name in needs:
                thumbs.append(f'<a href="#{html.escape(name)}" class="needs" title="{html.escape(needs[name])}">'
                              f'{html.escape(name)} (needs the main job)</a>')
            elif os.path.exists(png):
                thumbs.append(f'<a href="#{html.escape(name)}"><img src="{rel(png)}" alt="{html.escape(name)}" '
                              f'title="{html.escape(name)}"></a>')
            else:
                thumbs.append(f'<a href="#{html.escape(name)}">{html.escape(name)}</a>')
        a, n = (e.get("seeds_agree") or [0, 0])[:2]
        agree = e.get("agree_label") or f"{a}/{n}"   # claims.json of analysis/claims/report.py
        cls = VERDICT_CLASS.get(e.get("verdict"), "")
        ungated = (f'<br><span class="small">without the gate: {html.escape(e["ungated"])}</span>'
                   if e.get("ungated") else "")
        h.append(f'<tr class="{cls}"><td><b>{html.escape(e["id"])}</b> {html.escape(e.get("claim", ""))}</td>'
                 f'<td class="v">{html.escape(e.get("label", e.get("verdict", "")))}{ungated}</td>'
                 f'<td>{html.escape(e.get("ours") or e.get("reason") or "–")}</td><td>{html.escape(e.get("paper", ""))}</td>'
                 f'<td>{html.escape(agree)}</td><td>{"".join(thumbs)}</td></tr>')
    return "\n".join(h) + "</table>"


def protocol_line(claims_json: str | None) -> str:
    """The protocol the verdicts rest on, as the claims checker wrote it (claims.json
    `protocol_text`, analysis/claims/report.py `protocol_text`: one renderer for both pages)."""
    try:
        with open(claims_json or "", encoding="utf-8") as f:
            text = json.load(f).get("protocol_text")
    except (OSError, ValueError, AttributeError):
        return ""
    if not isinstance(text, str) or not text:
        return ""
    return f'<p class="proto"><b>Protocol:</b> {html.escape(text)}.</p>'


# ---------------------------------------------------------------- the page


def verdict_counts(claims_json: str) -> dict[str, int]:
    """Verdicts of the claims in claims.json (analysis/claims/): one per claim, not the
    verdicts of their parts (counting every 'verdict' string had the page say 12 pass where
    claims.md said 3)."""
    try:
        with open(claims_json, encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, ValueError):
        return {}
    counts: dict[str, int] = {}
    claims = data.get("claims") if isinstance(data, dict) else None
    for e in claims if isinstance(claims, list) else []:
        v = e.get("verdict") if isinstance(e, dict) else None
        if isinstance(v, str):
            counts[v] = counts.get(v, 0) + 1
    return counts


def read(path: str | None) -> str | None:
    if not path or not os.path.exists(path):
        return None
    with open(path, encoding="utf-8") as f:
        return f.read()


def needs_main_job(items: list[str]) -> dict[str, str]:
    """{figure: reason} of the --needs-main-job NAME:REASON arguments (the reason may be empty)."""
    out = {}
    for item in items:
        name, _, reason = item.partition(":")
        out[name.strip()] = reason.strip()
    return out


def run_table(runs: list[dict]) -> str:
    rows = ["<table><tr><th>kind</th><th>runs</th><th>axial stress [kPa]</th><th>seeds</th>"
            "<th>shear velocity [mm/s]</th><th>inertial number (median)</th></tr>"]
    kinds: dict[str, list[dict]] = {}
    for r in runs:
        kinds.setdefault(r["kind"], []).append(r)
    for kind, rs in kinds.items():
        sig = sorted({r["sigma_kPa"] for r in rs})
        seeds = sorted({r["seed"] for r in rs})
        vel = sorted({r["shear_velocity_mm_s"] for r in rs})
        inum = [r.get("inertial_number") for r in rs if r.get("inertial_number") is not None]
        irange = f"{min(inum):.2g} – {max(inum):.2g}" if inum else "–"
        rows.append(f"<tr><td>{kind}</td><td>{len(rs)}</td><td>{', '.join(f'{s:g}' for s in sig)}</td>"
                    f"<td>{', '.join(map(str, seeds))}</td><td>{', '.join(f'{v:g}' for v in vel)}</td>"
                    f"<td>{irange}</td></tr>")
    return "\n".join(rows) + "</table>"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--manifest", required=True)
    ap.add_argument("--figures-dir", required=True)
    ap.add_argument("--figures", nargs="*", default=[])
    ap.add_argument("--claims-json")
    ap.add_argument("--claims-md")
    ap.add_argument("--parameters")
    ap.add_argument("--needs-main-job", nargs="*", default=[], metavar="NAME:REASON",
                    help="figures not drawn here because they need the main job's HDF5 results")
    ap.add_argument("--note", help="a paragraph under the title (where the page comes from)")
    ap.add_argument("-o", "--output", required=True)
    a = ap.parse_args(argv)

    with open(a.manifest, encoding="utf-8") as f:
        man = json.load(f)
    base = os.path.dirname(os.path.abspath(a.output))

    def rel(p: str) -> str:
        return os.path.relpath(os.path.abspath(p), base).replace(os.sep, "/")

    profile = man.get("profile", "?")
    commit = man.get("commit", "unknown")
    dirty = " (with uncommitted changes)" if man.get("dirty") else ""
    runs = man.get("runs", [])
    seeds = man.get("seeds") or sorted({r["seed"] for r in runs})
    engine = sorted({r.get("engine_commit") for r in runs if r.get("engine_commit")})
    needs = needs_main_job(a.needs_main_job)

    h = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>crushbox: {html.escape(profile)} profile</title>",
        f"<style>{CSS}</style></head><body>",
        f"<h1>crushbox reproduction — profile <code>{html.escape(profile)}</code></h1>",
        f"<p>{html.escape(man.get('description', ''))}</p>",
        *([f'<p class="proto">{inline(a.note)}</p>'] if a.note else []),
        '<table class="meta">',
        f"<tr><td>profile</td><td>{html.escape(profile)}</td></tr>",
        f"<tr><td>commit</td><td><code>{html.escape(commit)}</code>{dirty}</td></tr>",
        f"<tr><td>engine commit (result files)</td><td>{', '.join(f'<code>{html.escape(e)}</code>' for e in engine) or '–'}</td></tr>",
        f"<tr><td>seeds</td><td>{', '.join(map(str, seeds))}</td></tr>",
        f"<tr><td>runs</td><td>{len(runs)} manifest entries, "
        f"{len({r['result'] for r in runs})} simulations</td></tr>",
        "</table>",
        run_table(runs),
        '<nav><a href="#claims">claims</a><a href="#figures">figures</a>'
        + (f'<a href="#parameters">parameters</a><a href="{rel(a.parameters)}">parameters.md</a>' if a.parameters else "")
        + f'<a href="{rel(a.manifest)}">manifest.json</a></nav>',
    ]

    h.append('<h2 id="claims">Claims (docs/spec.md §4)</h2>')
    h.append(protocol_line(a.claims_json))
    counts = verdict_counts(a.claims_json) if a.claims_json else {}
    if counts:
        h.append("<p>Verdicts: " + ", ".join(f"{html.escape(k)} {v}" for k, v in sorted(counts.items())) + ".</p>")
    h.append(verdict_grid(a.claims_json, a.figures_dir, rel, needs))
    md = read(a.claims_md)
    if md is None:
        h.append('<p class="missing">claims.md is missing.</p>')
    else:
        # the grid above is the summary; claims.md's own table and details follow, folded
        h.append("<details><summary>claims.md: definitions, every part and comparison</summary>"
                 + markdown(md, verdict_classes=True) + "</details>")
    if a.claims_json:
        h.append(f'<p>Machine-readable: <a href="{rel(a.claims_json)}">claims.json</a>.</p>')

    h.append('<h2 id="figures">Figures</h2>')
    for name in a.figures:
        png = os.path.join(a.figures_dir, f"{name}.png")
        pdf = os.path.join(a.figures_dir, f"{name}.pdf")
        cap = read(os.path.join(a.figures_dir, f"{name}.caption.md"))
        h.append(f'<figure id="{html.escape(name)}"><h3>{html.escape(name)}</h3>')
        if name in needs:
            why = f": {inline(needs[name])}" if needs[name] else ""
            h.append(f'<p class="needs"><b>needs the main job</b>{why}. Not drawn on this page.</p></figure>')
            continue
        if os.path.exists(png):
            h.append(f'<a href="{rel(png)}"><img src="{rel(png)}" alt="{html.escape(name)}"></a>')
        else:
            h.append(f'<p class="missing">{html.escape(name)}.png is missing.</p>')
        if os.path.exists(pdf):
            h.append(f'<p><a href="{rel(pdf)}">PDF</a></p>')
        h.append("<figcaption>" + (markdown(cap) if cap else '<p class="missing">no caption file</p>') + "</figcaption>")
        h.append("</figure>")

    if a.parameters and os.path.exists(a.parameters):
        h.append('<h2 id="parameters">Parameters</h2>')
        h.append(markdown(read(a.parameters) or ""))
    h.append(f"<p>Generated by workflow/scripts/make_index.py from {html.escape(rel(a.manifest))}.</p>")
    h.append("</body></html>")

    write_text_atomic(a.output, "\n".join(h) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
