#!/usr/bin/python3
"""The trend of protocol measures against a study parameter (docs/protocol.md): for each line
(e.g. a contact stiffness), the seed-ensemble mean of each measure in each of its tables
against the parameter's value for that table (e.g. the shear velocity), with error bars of
±2 standard errors (the ensemble test's margin), one panel per measure and row per group and
axial stress found in every table. Beside the figure a Markdown table of every plotted point
with the file it came from, so that each number in it is traceable.

    /usr/bin/python3 figures/protocol_trend.py --spec SPEC.json -o OUT.png --md OUT.md

SPEC: {"x_label": str, "log_x": bool, "measures": [str, ...],
       "lines": [{"label": str, "points": [{"table": str, "x": float, "file": TABLE.csv}, ...]}, ...]}

Writes OUT.png and OUT.pdf (figures.style.save_figure) and OUT.md, each atomically. Bad input:
one line naming the file and the key, exit status 2, nothing written.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from analysis import protocol  # noqa: E402
from analysis.atomic import write_text_atomic  # noqa: E402
from figures import style  # noqa: E402

import matplotlib.ticker  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402


def check_spec(spec) -> None:
    """Refuses a spec that is not the documented shape, naming the key."""
    if not isinstance(spec, dict):
        raise ValueError("the spec is not a mapping")
    for key, kind in (("x_label", str), ("log_x", bool), ("measures", list), ("lines", list)):
        if not isinstance(spec.get(key), kind):
            raise ValueError(f"key {key!r}: expected a {kind.__name__}")
    if not spec["measures"] or not all(isinstance(m, str) for m in spec["measures"]):
        raise ValueError("key 'measures': expected a non-empty list of measure names")
    if not spec["lines"]:
        raise ValueError("key 'lines': expected at least one line")
    for i, line in enumerate(spec["lines"]):
        if not isinstance(line, dict) or not isinstance(line.get("label"), str) or not line.get("points"):
            raise ValueError(f"key 'lines[{i}]': expected a label and at least one point")
        for j, p in enumerate(line["points"]):
            if not isinstance(p, dict) or not {"table", "x", "file"} <= set(p) \
                    or isinstance(p["x"], bool) or not isinstance(p["x"], (int, float)):
                raise ValueError(f"key 'lines[{i}].points[{j}]': expected table, numeric x and file")
            if spec["log_x"] and p["x"] <= 0:
                raise ValueError(f"key 'lines[{i}].points[{j}].x': {p['x']} on a logarithmic axis")


def points(spec: dict, tables: dict[str, dict]) -> tuple[list[tuple], list[dict]]:
    """(cells, rows): the (group, stress) cells every table has, and one row per line, point,
    cell and measure with the table's n, mean and se. A measure a table lacks in a cell is an
    error naming the file."""
    cells = sorted(set.intersection(*({k[:2] for k in t} for t in tables.values())),
                   key=lambda c: (c[0] == protocol.GROUP_UNBREAKABLE, c))
    if not cells:
        raise ValueError(", ".join(tables) + ": the tables share no group and axial stress")
    rows = []
    for line in spec["lines"]:
        for p in line["points"]:
            t = tables[p["file"]]
            for group, sigma in cells:
                for m in spec["measures"]:
                    c = t.get((group, sigma, m))
                    if c is None:
                        raise ValueError(f"{p['file']}: no measure {m!r} for {group} at {sigma:g} kPa "
                                         "(key 'measures')")
                    rows.append({"line": line["label"], "table": p["table"], "file": p["file"], "x": float(p["x"]),
                                 "group": group, "sigma_kPa": sigma, "measure": m, "unit": c["unit"],
                                 "n": c["n"], "mean": c["mean"], "se": c["se"]})
    return cells, rows


def markdown(spec: dict, rows: list[dict], title: str) -> str:
    out = [f"### {title}", "",
           f"Seed-ensemble mean and standard error of each measure against {spec['x_label']}; "
           "the figure's error bars are ±2 se.", "",
           f"| line | table | {spec['x_label']} | group | σ [kPa] | measure | n | mean | se | file |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        out.append(f"| {r['line']} | {r['table']} | {r['x']:g} | {r['group']} | {r['sigma_kPa']:g} | "
                   f"{r['measure']} [{r['unit']}] | {r['n']} | {protocol._num(r['mean'])} | "
                   f"{protocol._num(r['se'])} | `{r['file']}` |")
    return "\n".join(out) + "\n"


def plot(spec: dict, cells: list[tuple], rows: list[dict], out: Path) -> list[Path]:
    measures = spec["measures"]
    fig, axes = plt.subplots(len(cells), len(measures), figsize=(3.7 * len(measures), 3.0 * len(cells)),
                             squeeze=False)
    colours = [plt.cm.tab10(k % 10) for k in range(len(spec["lines"]))]
    for r_i, (group, sigma) in enumerate(cells):
        for c_i, m in enumerate(measures):
            ax = axes[r_i][c_i]
            unit = ""
            for line, colour in zip(spec["lines"], colours):
                pts = sorted((r for r in rows if r["line"] == line["label"] and r["group"] == group
                              and r["sigma_kPa"] == sigma and r["measure"] == m), key=lambda r: r["x"])
                unit = pts[0]["unit"]
                ns = sorted({r["n"] for r in pts})
                ax.errorbar([r["x"] for r in pts], [r["mean"] for r in pts],
                            yerr=[2 * (r["se"] or 0.0) for r in pts], color=colour, marker="o", ms=4,
                            lw=1.2, capsize=3,
                            label=f"{line['label']} (n = {'/'.join(map(str, ns))})")
            if spec["log_x"]:
                ax.set_xscale("log")
                ax.xaxis.set_minor_locator(matplotlib.ticker.NullLocator())
            # the tables' own values as ticks, printed plainly (a log axis prints 2x10^2)
            xs = sorted({r["x"] for r in rows})
            ax.set_xticks(xs, [f"{x:g}" for x in xs])
            ax.set_xlabel(spec["x_label"])
            ax.set_ylabel(f"{m} [{unit}]")
            ax.set_title(f"{style.group_label(group)}, {style.sigma_label(sigma)}", fontsize="small")
            if r_i == 0 and c_i == 0:
                ax.legend(fontsize="small")
    style.note(fig, "seed-ensemble means, error bars ±2 standard errors")
    fig.tight_layout(rect=(0, 0.05 / len(cells), 1, 1))  # room for the note under the axis labels
    return style.save_figure(fig, out.parent, out.stem)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--spec", required=True, help="the trend as JSON (see the module's docstring)")
    ap.add_argument("-o", "--output", required=True, type=Path, help="OUT.png (and OUT.pdf)")
    ap.add_argument("--md", required=True, type=Path, help="OUT.md, the table of the plotted points")
    ap.add_argument("--title", default="Trend")
    args = ap.parse_args(argv)
    try:
        spec = json.loads(args.spec)
        check_spec(spec)
    except ValueError as e:
        print(f"protocol_trend: --spec: {e}", file=sys.stderr)
        return 2
    tables = {}
    for p in [p for line in spec["lines"] for p in line["points"]]:
        try:
            tables.setdefault(p["file"], protocol.read_table(p["file"]))
        except (OSError, ValueError, KeyError) as e:
            print(f"protocol_trend: {p['file']}: {e}", file=sys.stderr)
            return 2
    try:
        cells, rows = points(spec, tables)
        text = markdown(spec, rows, args.title)
    except ValueError as e:
        print(f"protocol_trend: {e}", file=sys.stderr)
        return 2
    plot(spec, cells, rows, args.output)
    write_text_atomic(args.md, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
