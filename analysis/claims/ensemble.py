"""The ensemble of runs keyed by (group, axial stress, seed), and the comparisons built on it.

Every comparison pairs runs WITHIN a seed (one seed's groups at one stress share that seed's
specimen) and then pools the per-seed statistics across seeds (verdict.judge). A seed that
lacks one of the runs a comparison needs is left out of that comparison, never filled in
from another seed's specimen.
"""
from __future__ import annotations

import math
from typing import Callable

import numpy as np

from analysis.claims.runs import RunData, run_gates
from analysis.claims.verdict import Comparison, NotEvaluable, Part, Verdict, mean_of, verdict_of

# Comparison quantities (before any "/trend", "/pair") whose statistic reads the collective
# crushing onset: only these are gated by the onset-only run check (runs.ONSET_ONLY_CHECK).
ONSET_QUANTITIES = frozenset({"onset", "separation−onset", "onset−peak"})


def uses_onset(quantity: str) -> bool:
    return quantity.split("/")[0] in ONSET_QUANTITIES


def rank_trend(values: dict[int, float], cells: int) -> float | None:
    """The change from the first to the last of `cells` ordered cells on the least-squares
    line of value against rank, from the values at the ranks measured ({rank: value});
    None unless the first and the last cell and at least half of the cells are among them
    (a line through the two ends alone is their difference, not a trend)."""
    if 0 not in values or cells - 1 not in values or len(values) < max(2, (cells + 1) // 2):
        return None
    r = sorted(values)
    return float(np.polyfit(np.asarray(r, float), np.asarray([values[i] for i in r], float), 1)[0]) * (cells - 1)


def censored_side(terms: list[tuple[int | None, float]]) -> int | None:
    """The side of a linear combination of values, sum of weight × value, some of them
    censored: terms are (censor, weight), censor +1 (the true value is at least the one
    recorded), -1 (at most), 0 (unknown side) or None (measured). None if nothing censored
    bears on it; else +1 / -1 if every censored term pushes the combination that way, 0
    if they disagree."""
    sides = {0 if k == 0 else int(math.copysign(1, k * w)) for k, w in terms if k is not None and w != 0}
    if not sides:
        return None
    return sides.pop() if len(sides) == 1 else 0


class Ensemble:
    def __init__(self, runs: list[RunData], cfg: dict):
        self.runs = {(r.group, r.sigma_kPa, r.seed): r for r in runs}
        self.cfg = cfg
        # every reason a run fails a check (the report's list), and the reasons that gate a
        # comparison not reading the onset
        self.gates = {r.name: "; ".join(g) for r in runs if (g := run_gates(r, cfg))}
        self._gates_no_onset = {r.name: "; ".join(g) for r in runs if (g := run_gates(r, cfg, uses_onset=False))}

    def __bool__(self) -> bool:
        return bool(self.runs)

    def seeds(self) -> list[int]:
        return sorted({k[2] for k in self.runs})

    def sigmas(self) -> list[float]:
        return sorted({k[1] for k in self.runs})

    def groups(self, breakable_only: bool = False) -> list[str]:
        """Group names, weakest first (unbreakable last)."""
        rs = sorted(self.runs.values(), key=lambda r: (r.strength, r.group))
        out: list[str] = []
        for r in rs:
            if r.group not in out and (r.breakable or not breakable_only):
                out.append(r.group)
        return out

    def strength(self, group: str) -> float:
        return next(r.strength for r in self.runs.values() if r.group == group)

    def cell(self, group: str, sigma: float) -> dict[int, RunData]:
        """seed -> run of one (group, stress)."""
        return {k[2]: r for k, r in self.runs.items() if k[0] == group and k[1] == float(sigma)}

    def stresses_of(self, group: str) -> list[float]:
        return sorted({k[1] for k in self.runs if k[0] == group})

    def groups_at(self, sigma: float, breakable_only: bool = False) -> list[str]:
        return [g for g in self.groups(breakable_only) if self.cell(g, sigma)]

    def all_runs(self) -> list[RunData]:
        return list(self.runs.values())

    # -- comparison builders --------------------------------------------------------------
    def gated(self, names: list[str], quantity: str) -> dict[str, str]:
        """run name -> why it fails the run checks that apply to a comparison of `quantity`."""
        gates = self.gates if uses_onset(quantity) else self._gates_no_onset
        return {n: gates[n] for n in names if n in gates}

    def single(self, label: str, quantity: str, cell: dict[int, RunData],
               stat: Callable[[RunData], float | None], censor: Callable[[RunData], int | None] | None = None,
               **kw) -> Comparison:
        """Per seed, stat(run) (signed: > 0 holds); seeds where stat is None are left out.
        censor(run): the side on which the true statistic lies when the value is at a bound
        (+1 at least, -1 at most, 0 unknown), None when it is measured."""
        return self.multi(label, quantity, [cell], lambda rs: stat(rs[0]),
                          None if censor is None else (lambda rs: censor(rs[0])), **kw)

    def multi(self, label: str, quantity: str, cells: list[dict[int, RunData]],
              stat: Callable[[list[RunData]], float | None],
              censor: Callable[[list[RunData]], int | None] | None = None, **kw) -> Comparison:
        """Per seed having every cell, stat(runs in cell order); censor as in single()."""
        vals, used, cz = {}, [], {}
        seeds = sorted(set.intersection(*(set(c) for c in cells))) if cells else []
        for seed in seeds:
            rs = [c[seed] for c in cells]
            x = stat(rs)
            if x is not None and math.isfinite(x):
                vals[seed] = float(x)
                used += rs
                if censor is not None and (k := censor(rs)) is not None:
                    cz[seed] = k
        names = sorted({r.name for r in used})
        return Comparison(label, quantity, vals, names, self.gated(names, quantity), censored=cz, **kw)

    def trend(self, label: str, quantity: str, cells: list[tuple[str, dict[int, RunData]]],
              value: Callable[[RunData], float | None], increasing: bool, margin: float = 0.0,
              unit: str = "", censor: Callable[[RunData], int | None] | None = None) -> list[Comparison]:
        """A monotone claim over ordered cells (e.g. groups by q0 at one stress): the trend —
        per seed, the change from the first to the last cell on the least-squares line of
        value against the cells' rank (rank_trend: slope × (cells − 1), in units of value, so
        that the resolution margin applies as to a difference), signed by the claimed
        direction — and one reversal check per adjacent pair (paired difference within a seed;
        it can fail the part, never pass it). A seed lacking middle cells (a profile's
        `main.seeds_by_group`) measures the trend on the cells it has, at their ranks, if it
        has the first, the last and at least half of them (rank_trend); else it is left out.
        censor(run) marks a cell's value at a bound (as in single()); the trend and the pairs
        carry it with the sign of its weight (censored_side)."""
        sign = 1.0 if increasing else -1.0
        out: list[Comparison] = []
        if len(cells) < 2:
            return out
        cl = [c for _, c in cells]
        cen = censor or (lambda r: None)
        vals, used, cz = {}, [], {}
        for seed in sorted(set().union(*(set(c) for c in cl))):
            ranked = {i: c[seed] for i, c in enumerate(cl) if seed in c}
            xs = {i: value(r) for i, r in ranked.items()}
            xs = {i: float(x) for i, x in xs.items() if x is not None and math.isfinite(x)}
            t = rank_trend(xs, len(cl))
            if t is not None:
                vals[seed] = sign * t
                used += [ranked[i] for i in xs]
                mean_rank = sum(xs) / len(xs)
                k = censored_side([(cen(ranked[i]), sign * (i - mean_rank)) for i in xs])
                if k is not None:
                    cz[seed] = k
        names = " < ".join(n for n, _ in cells)
        run_names = sorted({r.name for r in used})
        out.append(Comparison(f"{label}: trend over {names}", quantity + "/trend", vals, run_names,
                              self.gated(run_names, quantity + "/trend"), margin=margin, unit=unit, censored=cz))
        for (na, ca), (nb, cb) in zip(cells, cells[1:]):
            def diff(rs):
                a, b = value(rs[0]), value(rs[1])
                return None if a is None or b is None else sign * (b - a)
            out.append(self.multi(f"{label}: {na} → {nb}", quantity + "/pair", [ca, cb], diff,
                                  lambda rs: censored_side([(cen(rs[0]), -sign), (cen(rs[1]), sign)]),
                                  margin=margin, unit=unit, only_fails=True))
        return out

    def trend_over_groups(self, comparisons: list[Comparison], quantity: str, value: Callable[[RunData], float | None],
                          increasing: bool, breakable_only: bool = False, unit: str = "") -> dict:
        """At every stress with ≥ 2 groups (and a breakable one): appends the trend over the
        groups, weakest first, to `comparisons`; returns {"<σ> kPa": {group: ensemble mean}}."""
        nums = {}
        for s in self.sigmas():
            gs = self.groups_at(s, breakable_only)
            if len(gs) < 2 or not any(self.strength(g) < math.inf for g in gs):
                continue
            nums[f"{s:g} kPa"] = {g: mean_of([value(r) for r in self.cell(g, s).values()]) for g in gs}
            comparisons += self.trend(f"{s:g} kPa", quantity, [(g, self.cell(g, s)) for g in gs], value,
                                      increasing, unit=unit)
        return nums


def top_row(nums: dict) -> tuple[str, dict]:
    """The highest stress's row of a {"<σ> kPa": row} table (the headline of a claim)."""
    k = max(nums, key=lambda x: float(x.split()[0]))
    return k, nums[k]


def group_trend_claim(E: Ensemble, cfg: dict, cid: str, part: str, quantity: str,
                      value: Callable[[RunData], float | None], increasing: bool, ok: str, headline: str,
                      fmt: str = "{:.3f}", joiner: str = ", ", breakable_only: bool = False) -> Verdict:
    """A claim of one part: `value` ordered by q0 at every stress (C2, C6); the headline is
    the highest stress's row of ensemble means."""
    p = Part(part)
    nums = E.trend_over_groups(p.comparisons, quantity, value, increasing, breakable_only)
    if not nums:
        raise NotEvaluable("no axial stress with two groups, one of them breakable")
    p.finish(cfg, ok)
    s0, row = top_row(nums)
    ours = f"{headline} at {s0}: " + joiner.join(f"{g} {fmt.format(v)}" for g, v in row.items())
    return verdict_of(cid, [p], {quantity.replace(" ", "_") + "_mean": nums}, ours)
