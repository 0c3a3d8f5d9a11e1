"""Verdict algebra: ensemble comparisons → pass / fail / inconclusive / not evaluable.

A Comparison is one statement measured per seed as a signed statistic (positive = the claim
holds: a paired difference within one seed's specimens, or a value minus a threshold). Its
verdict comes from the ensemble mean against t·SE plus a resolution margin
(config/claims.yaml `ensemble`); a comparison touching a run that fails the run checks is
not evaluable, whatever its numbers. A Part is a set of comparisons that must all hold.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

PASS, FAIL, INCONCLUSIVE, NOT_EVALUABLE = "pass", "fail", "inconclusive", "not evaluable"
VERDICTS = (PASS, FAIL, INCONCLUSIVE, NOT_EVALUABLE)
# Combining: a measured failure is a finding even where another part cannot be evaluated;
# a part resting on gated runs blocks a pass; an inconclusive part blocks a pass.
_RANK = {FAIL: 3, NOT_EVALUABLE: 2, INCONCLUSIVE: 1, PASS: 0}


class NotEvaluable(Exception):
    """The profile lacks the runs or snapshots a claim needs."""


@dataclass
class Comparison:
    label: str
    quantity: str                       # pooling key, and key of ensemble.fallback_sd
    values: dict[int, float]            # seed -> signed statistic (> 0: the claim holds)
    runs: list[str] = field(default_factory=list)
    gated: dict[str, str] = field(default_factory=dict)   # run -> why it fails the run checks
    margin: float = 0.0                 # resolution margin, units of the statistic
    band: tuple[float, float] | None = None   # two-sided: the value must lie inside (lo, hi)
    zero_fails: bool = False            # cumulative counts: "no growth" is the opposite
    only_fails: bool = False            # a reversal check: can fail a part, never pass it
    unit: str = ""
    # set by judge()
    verdict: str = NOT_EVALUABLE
    ungated: str | None = None
    mean: float | None = None
    se: float | None = None
    t: float | None = None
    sd_source: str = "none"

    @property
    def n(self) -> int:
        return len(self.values)

    def seed_agrees(self, seed: int) -> bool | None:
        """Whether this seed on its own goes the claimed way (None: seed not in it)."""
        if seed not in self.values:
            return None
        x = self.values[seed]
        if self.band is not None:
            return self.band[0] < x < self.band[1]
        if self.only_fails:  # a reversal check objects only to a step against the claim
            return x >= -self.margin
        return x > self.margin

    def text(self) -> str:
        if self.mean is None:
            return f"{self.label}: no value"
        u = f" {self.unit}" if self.unit else ""
        se = f" ± {self.se:.3g}" if self.se is not None else " (no scatter: one seed)"
        tail = f" (t = {self.t:.2f}, {self.sd_source})" if self.se is not None and self.t else ""
        v = self.verdict if self.verdict != NOT_EVALUABLE or not self.gated else \
            f"not evaluable: run checks (would be {self.ungated})"
        # a mean that is rounding noise against its scatter (the trend of equal values) reads 0
        mean = 0.0 if self.se and abs(self.mean) < 1e-9 * self.se else self.mean
        return f"{self.label}: {mean:.4g}{se}{u}, n = {self.n}{tail} → {v}"


def _tquantile(alpha: float, dof: int) -> float:
    from scipy import stats  # Debian python3-scipy
    return float(stats.t.ppf(1.0 - alpha, dof))


def judge(comparisons: list[Comparison], cfg: dict) -> None:
    """Sets each comparison's mean, SE and verdict; the scatter is pooled per quantity over
    the given comparisons when ensemble.pool_scatter (one part's comparisons at a time)."""
    e = cfg["ensemble"]
    alpha, pool, fallback = float(e["alpha"]), bool(e.get("pool_scatter", True)), e.get("fallback_sd") or {}
    groups: dict[str, list[Comparison]] = {}
    # reversal checks share alpha (Bonferroni): many adjacent pairs at alpha each would fail
    # a true but gentle trend by chance
    n_rev = sum(1 for c in comparisons if c.only_fails)
    for c in comparisons:
        groups.setdefault(c.quantity if pool else id(c), []).append(c)
    for members in groups.values():
        ss, dof = 0.0, 0
        for c in members:
            x = np.asarray(list(c.values.values()), dtype=float)
            if len(x) >= 2:
                # identical seeds have no scatter: exactly 0, not the rounding of their mean
                ss += float(np.sum((x - x.mean()) ** 2)) if np.ptp(x) > 0 else 0.0
                dof += len(x) - 1
        for c in members:
            x = np.asarray(list(c.values.values()), dtype=float)
            c.mean = (float(x[0]) if np.ptp(x) == 0 else float(x.mean())) if len(x) else None
            if not len(x):
                c.se, c.sd_source = None, "none"
            elif dof > 0:
                # pooled, but never below the comparison's own scatter: variances differ
                # between comparisons, and one seed's outlier must not vanish in the pool
                own = float(np.std(x, ddof=1)) if len(x) >= 2 and np.ptp(x) > 0 else 0.0
                c.se = max(math.sqrt(ss / dof), own) / math.sqrt(len(x))
                c.t = _tquantile(alpha / n_rev if c.only_fails else alpha, dof)
                c.sd_source = f"seed scatter, {dof} degrees of freedom" + (f" pooled over {len(members)}" if len(members) > 1 else "")
            elif c.quantity in fallback:
                c.se = float(fallback[c.quantity]) / math.sqrt(len(x))
                c.t = _tquantile(alpha / n_rev if c.only_fails else alpha, 10 ** 6)
                c.sd_source = "fallback scatter (config)"
            else:
                c.se, c.sd_source = None, "none"
            c.ungated = _decide(c)
            c.verdict = NOT_EVALUABLE if c.gated else c.ungated


def _decide(c: Comparison) -> str:
    if c.mean is None:
        return NOT_EVALUABLE
    if c.se is None:
        return INCONCLUSIVE
    w = c.t * c.se + c.margin
    if c.band is not None:
        lo, hi = c.band
        if lo < c.mean - w and c.mean + w < hi:
            return PASS
        if c.mean + w < lo or c.mean - w > hi:
            return FAIL
        return INCONCLUSIVE
    if c.mean - w > 0:
        return PASS
    if c.mean + w < 0 or (c.zero_fails and c.mean + c.t * c.se <= 0):
        return FAIL
    return INCONCLUSIVE


def all_of(verdicts: list[str]) -> str:
    """Every statement must hold: the worst verdict by fail > not evaluable > inconclusive > pass."""
    return max(verdicts, key=_RANK.__getitem__) if verdicts else NOT_EVALUABLE


@dataclass
class Part:
    """One checkable statement inside a claim: the comparisons that make it."""
    name: str
    comparisons: list[Comparison] = field(default_factory=list)
    verdict: str = NOT_EVALUABLE
    detail: str = ""
    ungated: str | None = None

    def finish(self, cfg: dict, ok_text: str, empty: str = "no runs to compare") -> "Part":
        judge(self.comparisons, cfg)
        main = [c for c in self.comparisons if not c.only_fails]
        if not main:
            self.verdict, self.detail = NOT_EVALUABLE, empty
            return self
        objections = [c for c in self.comparisons if c.only_fails and c.verdict in (FAIL, NOT_EVALUABLE)]
        self.verdict = all_of([c.verdict for c in main + objections])
        self.ungated = all_of([c.ungated for c in main] + [c.ungated for c in self.comparisons
                                                            if c.only_fails and c.ungated == FAIL])
        bad = [c for c in main + objections if c.verdict == self.verdict and c.verdict != PASS]
        counts = {v: sum(1 for c in main if c.verdict == v) for v in VERDICTS}
        head = ", ".join(f"{n} {v}" for v, n in counts.items() if n)
        if self.verdict == PASS:
            self.detail = f"{ok_text} ({head} of {len(main)} comparisons)"
        else:
            self.detail = f"{head} of {len(main)} comparisons; " + "; ".join(c.text() for c in bad[:4]) \
                + (f"; … {len(bad) - 4} more" if len(bad) > 4 else "")
        return self

    def gates(self) -> dict[str, str]:
        out = {}
        for c in self.comparisons:
            out.update(c.gated)
        return out


def combine(parts: list[Part]) -> str:
    return all_of([p.verdict for p in parts])


def seeds_agree(parts: list[Part], every_step: bool = True) -> tuple[int, int]:
    """(seeds whose own values go the claimed way in every comparison, seeds measured).
    every_step=False leaves out the reversal checks (only_fails) the ensemble did not fail:
    one seed's step between two adjacent cells is within that seed's scatter by design, so a
    trend over six groups can hold in every seed while some seed reverses some step."""
    seeds = sorted({s for p in parts for c in p.comparisons if not c.only_fails for s in c.values})
    ok = 0
    for s in seeds:
        a = [c.seed_agrees(s) for p in parts for c in p.comparisons
             if every_step or not c.only_fails or c.verdict == FAIL]
        ok += all(x is not False for x in a)
    return ok, len(seeds)


@dataclass
class Verdict:
    id: str
    verdict: str
    reason: str
    numbers: dict = field(default_factory=dict)
    parts: list[Part] = field(default_factory=list)
    runs: list[str] = field(default_factory=list)
    ours: str = ""                       # the headline number(s), beside the paper's
    gates: dict[str, str] = field(default_factory=dict)
    agree: tuple[int, int] = (0, 0)
    agree_trends: tuple[int, int] = (0, 0)   # the same without the reversal checks that held
    ungated: str | None = None           # what a gated verdict would be without the gate


def verdict_of(cid: str, parts: list[Part], numbers: dict, ours: str) -> Verdict:
    """The claim's verdict from its parts, with the runs, gates and seed agreement they used."""
    runs = sorted({r for p in parts for c in p.comparisons for r in c.runs})
    gates: dict[str, str] = {}
    for p in parts:
        gates.update(p.gates())
    v = combine(parts)
    reason = "; ".join(f"{p.name}: {p.verdict}" for p in parts)
    ungated = None
    if v == NOT_EVALUABLE and gates:
        ungated = all_of([p.ungated or NOT_EVALUABLE for p in parts])
        reason = f"{len(gates)} runs gated; without the gate: {ungated}. " + reason
    return Verdict(cid, v, reason, numbers, parts, runs, ours, gates, seeds_agree(parts),
                   seeds_agree(parts, every_step=False), ungated)


def mean_of(xs) -> float | None:
    xs = [x for x in xs if x is not None and math.isfinite(x)]
    return float(np.mean(xs)) if xs else None
