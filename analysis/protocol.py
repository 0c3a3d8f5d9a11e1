"""Seed-ensemble tables of the protocol studies (issue 16, docs/protocol.md).

    /usr/bin/python3 -m analysis.protocol table SUMMARY.json... -o TABLE.csv [--md TABLE.md]
    /usr/bin/python3 -m analysis.protocol compare A.csv B.csv --names A B -o CMP.md [--csv CMP.csv]

`table`: one row per (group, axial stress, measure): the number of seeds n, the mean, the
sample standard deviation (n - 1) and the standard error sd/sqrt(n) over the seeds.
`compare`: for each (group, stress, measure) in both tables, the difference of the means
(B - A), its standard error sqrt(se_A^2 + se_B^2) and the ensemble test of docs/protocol.md:
"no effect" when |difference| < 2 standard errors of the difference, "differs" when it is
larger, "too few seeds" below 2 seeds on either side.

The measures are read from the per-run summaries (analysis.summarise), so that they are
the claims' own definitions (config/claims.yaml `analysis`: the 0.5 mm running mean of the
peak, the residual window, the collective onset). Writes are atomic; bad input: one line
naming the file, exit 2.
"""
from __future__ import annotations

import argparse
import csv
import io
import json
import math
import sys

from analysis.atomic import write_text_atomic

GROUP_UNBREAKABLE = "unbreakable"
NO_EFFECT_SE = 2.0  # "no effect": |difference of means| < 2 standard errors of the difference
NO_EFFECT, DIFFERS, TOO_FEW = "no effect", "differs", "too few seeds"
FIELDS = ["group", "sigma_kPa", "measure", "unit", "n", "mean", "sd", "se", "seeds"]


def _mm(x):
    return None if x is None else 1e3 * x


def measures(s: dict) -> dict[str, tuple[float | None, str]]:
    """The studies' measures of one summary: name -> (value, unit); None where undefined
    (crushing measures of an unbreakable run, an onset that never happened)."""
    c = s.get("crushing") or {}
    out = {
        "peak_ratio": (s["peak"]["ratio"], "-"),
        "peak_displacement_mm": (_mm(s["peak"]["displacement_m"]), "mm"),
        "residual_ratio": (s["residual"]["ratio"], "-"),
        "final_height_change_mm": (_mm(s["height_change"]["final_m"]), "mm"),
        "inertial_number_median": ((s.get("inertial_number") or {}).get("median"), "-"),
        "wall_time_min": (None if s.get("wall_time_s") is None else s["wall_time_s"] / 60.0, "min"),
        "start_max_ratio": ((s.get("start") or {}).get("max_ratio_in_window"), "-"),
    }
    if not s.get("unbreakable"):
        for row in c.get("crushed_fraction_by", []):
            u = row["displacement_m"]
            if u and u > 0:
                out[f"crushed_fraction_by_{1e3 * u:g}mm"] = (row["fraction"], "-")
        out["onset_mm"] = (_mm(c.get("onset_displacement_m")), "mm")
        out["first_event_mm"] = (_mm(c.get("first_event_displacement_m")), "mm")
        out["crushed_fraction"] = (c.get("crushed_fraction"), "-")   # at the end of shear
        out["crushed_twice_fraction"] = (c.get("crushed_twice_fraction"), "-")
        st = s.get("start") or {}
        out["start_crushes"] = (st.get("crushes_in_window"), "-")
        out["start_trailing_wall_share"] = (st.get("trailing_wall_share"), "-")
        out["damping_work_fraction"] = ((s.get("engine_balances") or {}).get("damping_work_fraction"), "-")
    return out


def group_of(s: dict) -> str:
    return GROUP_UNBREAKABLE if s.get("unbreakable") else f"q{s['q0_MPa']:.2f}"


def stats(values: list[float]) -> tuple[int, float, float | None, float | None]:
    n = len(values)
    mean = sum(values) / n
    if n < 2:
        return n, mean, None, None
    sd = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1))
    return n, mean, sd, sd / math.sqrt(n)


def table(summaries: list[dict]) -> list[dict]:
    cells: dict[tuple, dict] = {}
    for s in summaries:
        key = (group_of(s), s["sigma_kPa"])
        for name, (value, unit) in measures(s).items():
            cell = cells.setdefault(key + (name,), {"unit": unit, "values": [], "seeds": []})
            if value is not None and math.isfinite(value):
                cell["values"].append(float(value))
                cell["seeds"].append(int(s["seed"]))
    rows = []
    for (group, sigma, name), cell in sorted(cells.items(), key=lambda kv: (kv[0][0] == GROUP_UNBREAKABLE,
                                                                          kv[0][0], kv[0][1], kv[0][2])):
        if not cell["values"]:
            continue
        n, mean, sd, se = stats(cell["values"])
        rows.append({"group": group, "sigma_kPa": sigma, "measure": name, "unit": cell["unit"], "n": n,
                     "mean": mean, "sd": sd, "se": se, "seeds": " ".join(map(str, sorted(cell["seeds"])))})
    return rows


def _num(x, fmt="{:.4g}") -> str:
    return "–" if x is None else fmt.format(x)


def to_csv(rows: list[dict]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=FIELDS, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r[k] is None else (f"{r[k]:.6g}" if isinstance(r[k], float) else r[k]))
                    for k in FIELDS})
    return buf.getvalue()


def to_markdown(rows: list[dict], title: str) -> str:
    out = [f"### {title}", "", "| group | σ [kPa] | measure | n | mean | sd | se | seeds |",
           "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        out.append(f"| {r['group']} | {r['sigma_kPa']:g} | {r['measure']} [{r['unit']}] | {r['n']} | "
                   f"{_num(r['mean'])} | {_num(r['sd'])} | {_num(r['se'])} | {r['seeds']} |")
    return "\n".join(out) + "\n"


def read_table(path: str) -> dict[tuple, dict]:
    with open(path, encoding="utf-8", newline="") as f:
        rows = list(csv.DictReader(f))
    if rows and set(FIELDS) - set(rows[0]):
        raise ValueError(f"{path}: not a protocol table (columns {', '.join(FIELDS)})")
    return keyed(rows)


def keyed(rows: list[dict]) -> dict[tuple, dict]:
    """Table rows (of `table`, or read back from its CSV) as {(group, stress, measure): cell},
    the form `compare` takes."""
    out = {}
    for r in rows:
        out[(r["group"], float(r["sigma_kPa"]), r["measure"])] = {
            "unit": r["unit"], "n": int(r["n"]), "mean": float(r["mean"]),
            "se": None if r["se"] in (None, "") else float(r["se"])}
    return out


def ensemble_test(a: dict, b: dict) -> tuple[float, float | None, str]:
    """The ensemble test of docs/protocol.md on two cells {n, mean, se}: (difference of the
    means b − a, its standard error √(se_a² + se_b²), verdict). "too few seeds" below 2
    seeds on either side; "no effect" when |difference| < 2 standard errors of the
    difference (or both sides have no scatter and equal means); "differs" otherwise."""
    d = b["mean"] - a["mean"]
    if a["se"] is None or b["se"] is None or a["n"] < 2 or b["n"] < 2:
        return d, None, TOO_FEW
    se = math.hypot(a["se"], b["se"])
    # no scatter on either side (e.g. nothing crushed twice): equal means are no effect
    return d, se, NO_EFFECT if abs(d) < NO_EFFECT_SE * se or (se == 0.0 and d == 0.0) else DIFFERS


def compare(a: dict, b: dict) -> list[dict]:
    """`ensemble_test` on every (group, stress, measure) in both keyed tables, B against A."""
    rows = []
    for key in [k for k in a if k in b]:
        ra, rb = a[key], b[key]
        d, se, verdict = ensemble_test(ra, rb)
        rows.append({"group": key[0], "sigma_kPa": key[1], "measure": key[2], "unit": ra["unit"],
                     "n_a": ra["n"], "mean_a": ra["mean"], "n_b": rb["n"], "mean_b": rb["mean"],
                     "difference": d, "se_difference": se,
                     "difference_in_se": None if not se else d / se, "verdict": verdict})
    return rows


def comparison_markdown(rows: list[dict], name_a: str, name_b: str) -> str:
    out = [f"### {name_b} against {name_a}", "",
           f"Difference of the seed-ensemble means ({name_b} − {name_a}) against its standard error; "
           f"\"no effect\" = |difference| < {NO_EFFECT_SE:g} standard errors.", "",
           f"| group | σ [kPa] | measure | n | mean {name_a} | mean {name_b} | difference | se | in se | verdict |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        out.append(f"| {r['group']} | {r['sigma_kPa']:g} | {r['measure']} [{r['unit']}] | {r['n_a']}/{r['n_b']} | "
                   f"{_num(r['mean_a'])} | {_num(r['mean_b'])} | {_num(r['difference'])} | "
                   f"{_num(r['se_difference'])} | {_num(r['difference_in_se'], '{:+.2f}')} | {r['verdict']} |")
    return "\n".join(out) + "\n"


def _load(path: str) -> dict:
    try:
        with open(path, encoding="utf-8") as f:
            s = json.load(f)
    except (OSError, ValueError) as e:
        raise ValueError(f"{path}: cannot read a summary: {e}") from None
    if s.get("format") != "crushbox.shear_summary":
        raise ValueError(f"{path}: not a crushbox shear summary (key 'format')")
    return s


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    t = sub.add_parser("table", help="seed-ensemble table of summaries")
    t.add_argument("summaries", nargs="+")
    t.add_argument("-o", "--output", required=True, help="CSV")
    t.add_argument("--md", help="Markdown table too")
    t.add_argument("--title", default="Seed ensemble")
    c = sub.add_parser("compare", help="ensemble test between two tables")
    c.add_argument("a")
    c.add_argument("b")
    c.add_argument("--names", nargs=2, default=["A", "B"])
    c.add_argument("-o", "--output", required=True, help="Markdown")
    args = ap.parse_args(argv)
    try:
        if args.cmd == "table":
            rows = table([_load(p) for p in args.summaries])
            write_text_atomic(args.output, to_csv(rows))
            if args.md:
                write_text_atomic(args.md, to_markdown(rows, args.title))
        else:
            rows = compare(read_table(args.a), read_table(args.b))
            write_text_atomic(args.output, comparison_markdown(rows, *args.names))
    except (ValueError, KeyError) as e:
        print(f"analysis.protocol: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
