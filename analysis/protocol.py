"""Seed-ensemble tables of the protocol studies (docs/protocol.md).

    /usr/bin/python3 -m analysis.protocol table SUMMARY.json... -o TABLE.csv [--md TABLE.md] [--curves C.csv]
    /usr/bin/python3 -m analysis.protocol compare A.csv B.csv --names A B -o CMP.md [--csv CMP.csv]

`table`: one row per (group, axial stress, measure): the number of seeds n, the mean, the
sample standard deviation (n - 1) and the standard error sd/sqrt(n) over the seeds.
`--curves`: the ensemble's mean curves (τ/σ, Δh, crushed fraction of the originals against
the shear displacement, mean and standard error over the seeds at CURVE_POINTS displacements
up to the shortest run's end), which figures/protocol_plot.py draws.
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

import numpy as np

from analysis import metrics
from analysis.atomic import write_text_atomic

GROUP_UNBREAKABLE = "unbreakable"
NO_EFFECT_SE = 2.0  # "no effect": |difference of means| < 2 standard errors of the difference
NO_EFFECT, DIFFERS, TOO_FEW = "no effect", "differs", "too few seeds"
FIELDS = ["group", "sigma_kPa", "measure", "unit", "n", "mean", "sd", "se", "seeds"]
CURVE_FIELDS = ["group", "sigma_kPa", "measure", "unit", "shear_displacement_mm", "n", "mean", "se"]
CURVE_POINTS = 201  # displacements of the mean curves, evenly spaced from 0 to the shortest run's end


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
        # the specimen's contacts at the first step, and their mean after the ramp
        "coordination_start": ((s.get("coordination") or {}).get("initial"), "-"),
        "coordination_mean": ((s.get("coordination") or {}).get("mean_after_ramp"), "-"),
        "wall_time_min": (None if s.get("wall_time_s") is None else s["wall_time_s"] / 60.0, "min"),
        "start_max_ratio": ((s.get("start") or {}).get("max_ratio_in_window"), "-"),
        "damping_work_fraction": ((s.get("engine_balances") or {}).get("damping_work_fraction"), "-"),
        # does the servo hold the axial stress (the claims' run check of the same name)?
        "servo_mean_abs_deviation": ((s.get("servo") or {}).get("mean_abs_deviation"), "-"),
    }
    if s.get("unbreakable"):
        # what a group of strength q0 would crush on these stress histories, without cascades
        for q0, f in ((s.get("stress_history") or {}).get("weibull_crushed_fraction") or {}).items():
            out[f"weibull_crushed_q{q0}"] = (f, "-")
    else:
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
        b = s.get("engine_balances") or {}
        out["growth_work_fraction"] = (_ratio(b.get("growth_work_J"), b.get("wall_work_J")), "-")
        # Children paused or still growing at the end hold less than their parents' volume:
        # part of a breakable run's height change is this deficit, not dilatancy.
        vb = s.get("volume_balance")
        out["solid_volume_missing_fraction"] = (None if vb is None else 1.0 - vb, "-")
        gen = c.get("events_by_generation") or []
        out["child_crush_share"] = (_ratio(sum(gen[1:]), sum(gen)) if gen else None, "-")
    return out


def _ratio(a, b):
    """a/b, None where either is missing or b is not positive (a run without wall work)."""
    return None if a is None or b is None or not b > 0 else a / b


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


def run_curves(s: dict) -> tuple[np.ndarray, dict[str, tuple[np.ndarray, str]]]:
    """One summary's curves against the shear displacement u [mm]: τ/σ, Δh [mm] and, for a
    breakable run, the crushed fraction of the originals and the particle count per original."""
    c = s["curves"]
    u = 1e3 * np.asarray(c["shear_displacement_m"], dtype=float)
    out = {"stress_ratio": (metrics.stress_ratio(np.asarray(c["shear_stress_Pa"], dtype=float),
                                                 s["axial_stress_Pa"]), "-"),
           "height_change_mm": (1e3 * np.asarray(c["height_change_m"], dtype=float), "mm")}
    if not s.get("unbreakable"):
        n0 = s["particles"]["original_count"]
        out["crushed_fraction"] = (np.asarray(c["crushed_originals"], dtype=float) / n0, "-")
        # every crush turns one particle into four: the cascade's size where fragments crush too
        out["particles_per_original"] = (1.0 + 3.0 * np.asarray(c["crush_events_total"], dtype=float) / n0, "-")
    return u, out


def curves(summaries: list[dict]) -> list[dict]:
    """Mean and standard error over the seeds of each cell's curves (run_curves), on
    CURVE_POINTS displacements up to the shortest run's end."""
    cells: dict[tuple, list] = {}
    for s in summaries:
        cells.setdefault((group_of(s), s["sigma_kPa"]), []).append(run_curves(s))
    rows = []
    for (group, sigma), runs in sorted(cells.items(), key=lambda kv: (kv[0][0] == GROUP_UNBREAKABLE, kv[0])):
        grid = np.linspace(0.0, min(u[-1] for u, _ in runs), CURVE_POINTS)
        for name in runs[0][1]:
            unit = runs[0][1][name][1]
            y = np.array([np.interp(grid, u, m[name][0]) for u, m in runs])
            n = len(y)
            mean = y.mean(axis=0)
            se = y.std(axis=0, ddof=1) / math.sqrt(n) if n > 1 else [None] * len(grid)
            rows += [{"group": group, "sigma_kPa": sigma, "measure": name, "unit": unit,
                      "shear_displacement_mm": float(g), "n": n, "mean": float(m),
                      "se": None if e is None else float(e)} for g, m, e in zip(grid, mean, se)]
    return rows


def read_curves(path: str) -> dict[tuple, dict[str, np.ndarray]]:
    """(group, σ [kPa], measure) -> {"u", "mean", "se" (NaN where n < 2)} of a curves CSV."""
    with open(path, encoding="utf-8", newline="") as f:
        rows = list(csv.DictReader(f))
    if rows and set(CURVE_FIELDS) - set(rows[0]):
        raise ValueError(f"{path}: not a protocol curves table (columns {', '.join(CURVE_FIELDS)})")
    out: dict[tuple, dict[str, list]] = {}
    for r in rows:
        c = out.setdefault((r["group"], float(r["sigma_kPa"]), r["measure"]),
                           {"u": [], "mean": [], "se": [], "n": int(r["n"]), "unit": r["unit"]})
        c["u"].append(float(r["shear_displacement_mm"]))
        c["mean"].append(float(r["mean"]))
        c["se"].append(float(r["se"]) if r["se"] else math.nan)
    return {k: {**v, **{f: np.asarray(v[f]) for f in ("u", "mean", "se")}} for k, v in out.items()}


def _num(x, fmt="{:.4g}") -> str:
    return "–" if x is None else fmt.format(x)


def to_csv(rows: list[dict], fields: list[str] = FIELDS) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=fields, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r[k] is None else (f"{r[k]:.6g}" if isinstance(r[k], float) else r[k]))
                    for k in fields})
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
    t.add_argument("--curves", help="CSV of the ensemble's mean curves too")
    c = sub.add_parser("compare", help="ensemble test between two tables")
    c.add_argument("a")
    c.add_argument("b")
    c.add_argument("--names", nargs=2, default=["A", "B"])
    c.add_argument("-o", "--output", required=True, help="Markdown")
    args = ap.parse_args(argv)
    try:
        if args.cmd == "table":
            summaries = [_load(p) for p in args.summaries]
            rows = table(summaries)
            write_text_atomic(args.output, to_csv(rows))
            if args.curves:
                write_text_atomic(args.curves, to_csv(curves(summaries), CURVE_FIELDS))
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
