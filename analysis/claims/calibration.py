"""The checker's error rates and power, measured by simulation through its own verdict code.

A simulated claim is a list of parts, each a list of comparison specs (true mean, seed sd,
margin, band, reversal check or not). Every draw gives each comparison n seeds of normal
scatter around its true mean and runs them through Part.finish and verdict_of, exactly as a
profile's comparisons are judged; the claim-level pass / fail / inconclusive rates over the
draws are the measurement.

- Null worlds (tests/analysis/test_calibration.py): at the edge of the pass null (one
  statement at its margin, the others far on the pass side) the pass rate must not exceed
  alpha; at the edge of the fail null (every comparison at −margin) the fail rate must not.
- Observed worlds: the true means and sds are a claims.json's own ensemble means and seed
  sds, so the rates are the power of that profile's verdicts at n seeds.

    /usr/bin/python3 -m analysis.claims.calibration --null
    /usr/bin/python3 -m analysis.claims.calibration --claims results/default/claims.json \\
        --seeds 3 5 10 --draws 400 --out power.md
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from analysis.atomic import write_text_or_stdout
from analysis.claims.verdict import FAIL, INCONCLUSIVE, PASS, Comparison, Part, verdict_of


@dataclass(frozen=True)
class Spec:
    """One comparison of a simulated world: its true mean and seed sd (statistic's units)."""
    mean: float
    sd: float
    margin: float = 0.0
    band: tuple[float, float] | None = None
    only_fails: bool = False


def noise(rng: np.random.Generator, n: int, kind: str = "normal") -> np.ndarray:
    """n draws of unit-variance, zero-mean seed scatter: normal, heavy-tailed (Student's t
    with 3 degrees of freedom), or skewed to the right: a centred lognormal of log-sd 0.5
    ("skew", skewness 1.75) or 1 ("strong-skew", skewness 6.2)."""
    if kind == "normal":
        return rng.normal(0.0, 1.0, n)
    if kind == "t3":
        return rng.standard_t(3, n) / math.sqrt(3.0)
    if kind in SKEW:
        w = math.exp(SKEW[kind] ** 2)
        return (rng.lognormal(0.0, SKEW[kind], n) - math.sqrt(w)) / math.sqrt((w - 1) * w)
    raise ValueError(f"unknown noise {kind!r}")


SKEW = {"skew": 0.5, "strong-skew": 1.0}
NOISES = ("normal", "t3", *SKEW)


def draw_claim(parts: list[list[Spec]], n: int, rng: np.random.Generator, cfg: dict, kind: str = "normal") -> str:
    """One draw: every comparison measured on n seeds, the claim judged by the checker."""
    ps = []
    for i, specs in enumerate(parts):
        p = Part(f"part {i}", explain=False)
        for j, s in enumerate(specs):
            vals = s.mean + s.sd * noise(rng, n, kind)
            p.comparisons.append(Comparison(f"c{i}.{j}", f"q{i}.{j}", {k + 1: float(v) for k, v in enumerate(vals)},
                                            margin=s.margin, band=s.band, only_fails=s.only_fails))
        ps.append(p.finish(cfg, ""))
    return verdict_of("sim", ps, {}, "").verdict


def rates(parts: list[list[Spec]], n: int, draws: int, rng: np.random.Generator, cfg: dict,
          kind: str = "normal") -> dict:
    """Claim-level rates over `draws` draws, each with its Monte-Carlo standard error."""
    counts = {PASS: 0, FAIL: 0, INCONCLUSIVE: 0}
    for _ in range(draws):
        v = draw_claim(parts, n, rng, cfg, kind)
        counts[v] = counts.get(v, 0) + 1
    out = {}
    for v in (PASS, FAIL, INCONCLUSIVE):
        p = counts.get(v, 0) / draws
        out[v] = p
        out[v + "_mc_se"] = math.sqrt(max(p * (1 - p), 1.0 / draws) / draws)
    out["draws"] = draws
    return out


# Null worlds: per comparison a seed sd drawn log-uniformly over a 25:1 range, because the
# comparisons of one part differ widely in scatter (docs/claims.md, "Calibration"); the
# margin is much smaller.
SD_RANGE = (0.2, 5.0)
MARGIN = 0.1


def unequal_sds(k: int, rng: np.random.Generator) -> np.ndarray:
    return np.exp(rng.uniform(math.log(SD_RANGE[0]), math.log(SD_RANGE[1]), k))


def edge_of_pass_null(k: int, rng: np.random.Generator) -> list[list[Spec]]:
    """One statement exactly at its margin (not shown to hold), the k − 1 others far on the
    pass side: the least favourable world for a false pass of an intersection-union test."""
    s = unequal_sds(k, rng)
    return [[Spec(MARGIN, s[0], MARGIN)] + [Spec(MARGIN + 40 * x, x, MARGIN) for x in s[1:]]]


def edge_of_fail_null(k: int, rng: np.random.Generator) -> list[list[Spec]]:
    """Every comparison at −margin (not shown to fail), in two parts, a third of the first
    part's comparisons reversal checks: the least favourable world for a false fail."""
    s = unequal_sds(k, rng)
    half = k // 2
    return [[Spec(-MARGIN, x, MARGIN, only_fails=(i % 3 == 2)) for i, x in enumerate(s[:half])],
            [Spec(-MARGIN, x, MARGIN) for x in s[half:]]]


def null_table(seeds=(2, 3, 5), sizes=(4, 20, 75), draws=None, seed: int = 0, alpha: float = 0.025,
               kind: str = "normal") -> list[dict]:
    """The claim-level false-pass and false-fail rates at the edges of the nulls."""
    draws = draws or {4: 2000, 20: 1000, 75: 400}
    cfg = {"ensemble": {"alpha": alpha, "fallback_sd": {}}}
    rows = []
    for k in sizes:
        for n in seeds:
            rng = np.random.default_rng(seed + 100 * n + k)
            fp = rates(edge_of_pass_null(k, rng), n, draws[k], rng, cfg, kind)
            ff = rates(edge_of_fail_null(k, rng), n, draws[k], rng, cfg, kind)
            rows.append({"comparisons": k, "seeds": n, "false_pass": fp, "false_fail": ff, "noise": kind})
    return rows


def render_null(rows: list[dict], alpha: float = 0.025) -> str:
    kind = rows[0].get("noise", "normal") if rows else "normal"
    L = [f"Claim-level error rates at the edges of the nulls (stated level {alpha:g} per side; {kind} scatter, "
         f"seed sds log-uniform over {SD_RANGE[0]:g}–{SD_RANGE[1]:g}, margin {MARGIN:g}; ± Monte-Carlo se):", "",
         "| comparisons | seeds | draws | false pass | false fail |", "|---|---|---|---|---|"]
    for r in rows:
        fp, ff = r["false_pass"], r["false_fail"]
        L.append(f"| {r['comparisons']} | {r['seeds']} | {fp['draws']} | {fp[PASS]:.2%} ± {fp[PASS + '_mc_se']:.2%} | "
                 f"{ff[FAIL]:.2%} ± {ff[FAIL + '_mc_se']:.2%} |")
    return "\n".join(L) + "\n"


def observed_world(claim: dict) -> list[list[Spec]]:
    """A claims.json claim's parts as specs: each comparison's ensemble mean and own seed sd
    (0 for identical seeds, which then stay identical; comparisons on a single seed, with no
    scatter to draw from, are left out). Censoring is not simulated: a censored comparison is
    drawn as if its recorded values were measured."""
    out = []
    for p in claim.get("parts", []):
        specs = []
        for c in p.get("comparisons", []):
            vals = [v for v in (c.get("values") or {}).values() if v is not None]
            if len(vals) < 2 or c.get("mean") is None:
                continue
            band = tuple(c["band"]) if c.get("band") else None
            specs.append(Spec(float(c["mean"]), float(np.std(vals, ddof=1)) if np.ptp(vals) > 0 else 0.0,
                              float(c.get("margin") or 0.0),
                              band, bool(c.get("only_fails"))))
        if any(not s.only_fails for s in specs):
            out.append(specs)
    return out


def power_table(report: dict, seeds: list[int], draws: int, seed: int = 0) -> list[dict]:
    """Per claim and seed count: the claim-level pass / fail / inconclusive rates in the world
    whose true effects and scatters are the report's own."""
    rng = np.random.default_rng(seed)
    cfg = {"ensemble": dict(report.get("ensemble") or {"alpha": 0.025})}
    rows = []
    for claim in report["claims"]:
        world = observed_world(claim)
        row = {"id": claim["id"], "verdict": claim["verdict"],
               "comparisons": sum(len(p) for p in world)}
        for n in seeds:
            row[n] = rates(world, n, draws, rng, cfg) if world else None
        rows.append(row)
    return rows


def render(rows: list[dict], seeds: list[int], source: str, draws: int) -> str:
    L = [f"Power of the verdicts in the world of `{source}` (true means and seed sds = its ensemble means and "
         f"own sds, normal scatter, censoring not simulated, single-seed comparisons left out; {draws} draws per "
         "cell; pass / fail rate at n seeds):", "",
         "| claim | verdict there | comparisons | " + " | ".join(f"{n} seeds: pass / fail" for n in seeds) + " |",
         "|---|---|---|" + "---|" * len(seeds)]
    for r in rows:
        cells = [("–" if r[n] is None else f"{r[n][PASS]:.0%} / {r[n][FAIL]:.0%}") for n in seeds]
        L.append(f"| {r['id']} | {r['verdict']} | {r['comparisons']} | " + " | ".join(cells) + " |")
    return "\n".join(L) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Power of a profile's claim verdicts, by simulation.")
    ap.add_argument("--claims", type=Path, help="a claims.json: the power of its verdicts")
    ap.add_argument("--null", action="store_true", help="the error rates at the edges of the nulls")
    ap.add_argument("--noise", choices=NOISES, default="normal",
                    help="seed scatter of the null worlds")
    ap.add_argument("--seeds", type=int, nargs="+", default=[3, 5, 10])
    ap.add_argument("--draws", type=int, default=400)
    ap.add_argument("--out", type=Path, help="markdown table (default: stdout)")
    a = ap.parse_args(argv)
    if a.null:
        text = render_null(null_table(kind=a.noise))
        write_text_or_stdout(a.out, text)
        return 0
    if a.claims is None:
        print("calibration: give --claims FILE or --null", file=sys.stderr)
        return 2
    try:
        report = json.loads(a.claims.read_text(encoding="utf-8"))
        report["claims"]
    except (OSError, ValueError, KeyError, TypeError) as e:
        print(f"calibration: {a.claims}: cannot read claims ({e})", file=sys.stderr)
        return 2
    if any(n < 2 for n in a.seeds) or a.draws < 1:
        print("calibration: --seeds must be ≥ 2 and --draws ≥ 1", file=sys.stderr)
        return 2
    text = render(power_table(report, a.seeds, a.draws), a.seeds, str(a.claims), a.draws)
    write_text_or_stdout(a.out, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
