"""Verdict algebra: ensemble comparisons → pass / fail / inconclusive / not evaluable.

A Comparison is one statement measured per seed as a signed statistic (positive = the claim
holds): a paired difference within one seed's specimens, or a value minus a threshold. Each
comparison is tested on its own seeds alone (docs/claims.md, "Ensemble verdicts"):
- **t-test**: its own mean, its own standard deviation and n − 1 degrees of freedom; no
  scatter is borrowed from other comparisons, whose variances differ.
- **exact**: identical values on every seed and none censored (a statistic fixed by the
  design, such as two groups sheared from one specimen compared before the shear): no
  sampling scatter, decided by the value against the margin.
- **sign test**: some seed's value is censored (at a bound of what can be measured: a curve
  separating at the first output row, an onset after the end of the test), so its size is
  unknown; only the side of the margin on which each seed lies is used.
- **fallback**: one seed, and a configured scatter for its quantity (z-test); else nothing is
  measured and the comparison is inconclusive.

Each comparison gets two one-sided p-values: p_pass against "the true value is at most the
margin" and p_fail against "the true value is at least −margin". Within one claim:
- a statement passes when its p_pass ≤ α, and the claim passes only if every statement of
  every part passes (an intersection–union test: the claim's false-pass rate is ≤ α, with no
  correction needed);
- Holm's step-down over the p_fail of all the claim's comparisons (statements and reversal
  checks, every part) decides which fail; the claim fails if one does (its family-wise
  false-fail rate is ≤ α).
The rates are measured by simulation in tests/analysis/test_calibration.py.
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
# Seed counts searched for the power statement of an inconclusive part.
_MAX_SEEDS = 10_000


class NotEvaluable(Exception):
    """The profile lacks the runs or snapshots a claim needs."""


@dataclass
class Comparison:
    label: str
    quantity: str                       # what is compared (key of ensemble.fallback_sd)
    values: dict[int, float]            # seed -> signed statistic (> 0: the claim holds)
    runs: list[str] = field(default_factory=list)
    gated: dict[str, str] = field(default_factory=dict)   # run -> why it fails the run checks
    margin: float = 0.0                 # resolution margin, units of the statistic
    band: tuple[float, float] | None = None   # two-sided: the value must lie inside (lo, hi)
    zero_fails: bool = False            # cumulative counts: "no growth" is the opposite
    only_fails: bool = False            # a reversal check: can fail a part, never pass it
    unit: str = ""
    # seed -> +1 (the true statistic is at least the value), -1 (at most), 0 (side unknown)
    censored: dict[int, int] = field(default_factory=dict)
    # set by judge()
    verdict: str = NOT_EVALUABLE
    ungated: str | None = None
    mean: float | None = None
    se: float | None = None
    t: float | None = None              # one-sided critical value at alpha (t·SE: the pass margin)
    dof: float | None = None
    method: str = "none"
    p_pass: float = 1.0
    p_fail: float = 1.0
    fail_level: float | None = None     # Holm's level at this comparison's rank in its claim
    sd_source: str = "none"
    # per seed, the side of the margin it is known to lie on (_side): what the sign test counts
    sides: dict[int, int] = field(default_factory=dict)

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

    def against(self) -> bool:
        """The point estimate goes against the claim (outside the margin)."""
        if self.mean is None:
            return False
        if self.band is not None:
            return self.mean < self.band[0] - self.margin or self.mean > self.band[1] + self.margin
        return self.mean < -self.margin

    def text(self) -> str:
        if self.mean is None:
            return f"{self.label}: no value"
        u = f" {self.unit}" if self.unit else ""
        se = f" ± {self.se:.3g}" if self.se else " (no scatter)" if self.method == "exact" else \
            "" if "sign test" in self.sd_source else " (no scatter: one seed)"
        how = f"{self.sd_source}, {self.dof:g} dof" if self.method in ("t-test", "bounded t-test") else self.sd_source
        ps = f", p_pass = {self.p_pass:.2g}, p_fail = {self.p_fail:.2g}" if self.method != "none" else ""
        v = self.verdict if self.verdict != NOT_EVALUABLE or not self.gated else \
            f"not evaluable: run checks (would be {self.ungated})"
        # a mean that is rounding noise against its scatter (the trend of equal values) reads 0
        mean = 0.0 if self.se and abs(self.mean) < 1e-9 * self.se else self.mean
        return f"{self.label}: {mean:.4g}{se}{u}, n = {self.n} ({how}{ps}) → {v}"


def _t():
    from scipy import stats  # Debian python3-scipy
    return stats


def tquantile(alpha: float, dof: float) -> float:
    """One-sided Student quantile at alpha (the normal's for infinite dof)."""
    from scipy import special
    return float(special.ndtri(1.0 - alpha) if math.isinf(dof) else special.stdtrit(dof, 1.0 - alpha))


def _sf(x: float, dof: float) -> float:
    """P(T ≥ x), Student's t with dof degrees of freedom (the normal for infinite dof)."""
    from scipy import special
    return float(special.ndtr(-x) if math.isinf(dof) else special.stdtr(dof, -x))


def _pvalues(c: Comparison, mean: float, se: float, dof: float) -> tuple[float, float]:
    """(p_pass, p_fail) of a mean with standard error se > 0."""
    m = c.margin
    if c.band is not None:
        lo, hi = c.band
        p_pass = max(_sf((mean - lo - m) / se, dof), _sf((hi - m - mean) / se, dof))
        p_fail = min(1.0, 2 * min(_sf((lo - m - mean) / se, dof), _sf((mean - hi - m) / se, dof)))
        return p_pass, p_fail
    return _sf((mean - m) / se, dof), _sf(-(mean + m) / se, dof)


def _exact(c: Comparison, x: float) -> tuple[float, float]:
    m = c.margin
    if c.band is not None:
        lo, hi = c.band
        return float(not lo + m < x < hi - m), float(not (x < lo - m or x > hi + m))
    fails = x < -m or (c.zero_fails and x <= 0)
    return float(not x > m), float(not fails)


def _side(c: Comparison, x: float, cz: int | None) -> int:
    """+1: this seed is known to lie on the pass side of the margin, -1: on the fail side,
    0: unknown (a censored value whose bound points across the margin). Bands: ±2 for the
    fail side below / above."""
    m = c.margin
    if c.band is not None:
        lo, hi = c.band
        if cz is None and lo + m < x < hi - m:
            return 1
        if x < lo - m and cz in (None, -1):
            return -1
        if x > hi + m and cz in (None, 1):
            return -2
        return 0
    if x > m and cz in (None, 1):
        return 1
    if x < -m and cz in (None, -1):
        return -1
    return 0


def _binom_tail(k: int, n: int) -> float:
    """P(Bin(n, 1/2) ≥ k)."""
    return float(sum(math.comb(n, i) for i in range(k, n + 1))) / 2.0 ** n


def measure(c: Comparison, cfg: dict) -> None:
    """Sets the comparison's mean, scatter, method and p-values from its own seeds."""
    e = cfg["ensemble"]
    alpha, fallback = float(e["alpha"]), e.get("fallback_sd") or {}
    x = np.asarray(list(c.values.values()), dtype=float)
    n = len(x)
    c.se, c.t, c.dof, c.p_pass, c.p_fail = None, None, None, 1.0, 1.0
    if not n:
        c.mean, c.method, c.sd_source = None, "none", "none"
        return
    # identical seeds: exactly that value, not the rounding of their mean
    c.mean = float(x[0]) if np.ptp(x) == 0 else float(x.mean())
    cz = {s: c.censored[s] for s in c.values if s in c.censored}
    c.sides = {s: _side(c, v, cz.get(s)) for s, v in c.values.items()}
    if cz:
        sides = list(c.sides.values())
        k_pass = sum(1 for s in sides if s == 1)
        c.method, c.sd_source = "sign test", f"sign test, {len(cz)} of {n} seeds censored"
        c.p_pass = _binom_tail(k_pass, n) if k_pass else 1.0
        if c.band is None:
            k_fail = sum(1 for s in sides if s == -1)
            c.p_fail = _binom_tail(k_fail, n) if k_fail else 1.0
            bounds = set(cz.values())
            if n >= 2 and np.ptp(x) > 0 and len(bounds) == 1 and 0 not in bounds:
                # Every bound points one way, so the recorded values are one-sided bounds of
                # the true ones: a t-test on them is valid for that side (a mean shown above
                # the margin stays above it when the true values are larger).
                c.dof = float(n - 1)
                c.se = float(np.std(x, ddof=1)) / math.sqrt(n)
                c.t = tquantile(alpha, c.dof)
                p_pass, p_fail = _pvalues(c, c.mean, c.se, c.dof)
                if bounds == {1}:
                    c.p_pass, side = p_pass, "pass"
                else:
                    c.p_fail, side = p_fail, "fail"
                c.method, c.sd_source = "bounded t-test", \
                    f"t-test on bounds for the {side} side, sign test for the other ({len(cz)} of {n} seeds censored)"
        else:
            k_lo, k_hi = sum(1 for s in sides if s == -1), sum(1 for s in sides if s == -2)
            c.p_fail = min(1.0, 2 * min(_binom_tail(k_lo, n) if k_lo else 1.0, _binom_tail(k_hi, n) if k_hi else 1.0))
    elif n >= 2 and np.ptp(x) == 0:
        c.method, c.sd_source, c.se = "exact", "identical on every seed", 0.0
        c.p_pass, c.p_fail = _exact(c, c.mean)
    elif n >= 2:
        c.dof = float(n - 1)
        c.se = float(np.std(x, ddof=1)) / math.sqrt(n)
        c.method, c.sd_source = "t-test", "seed scatter"
        c.t = tquantile(alpha, c.dof)
        c.p_pass, c.p_fail = _pvalues(c, c.mean, c.se, c.dof)
    elif c.quantity in fallback:
        c.dof = math.inf
        c.se = float(fallback[c.quantity])
        c.method, c.sd_source = "fallback", "fallback scatter (config)"
        c.t = tquantile(alpha, c.dof)
        c.p_pass, c.p_fail = _pvalues(c, c.mean, c.se, c.dof)
    else:
        c.method, c.sd_source = "none", "none"


def holm(ps: list[float], alpha: float) -> tuple[list[bool], list[float]]:
    """Holm's step-down: which of the hypotheses with p-values ps are rejected at
    family-wise level alpha, and each one's level at its rank."""
    order = sorted(range(len(ps)), key=lambda i: ps[i])
    rejected, levels = [False] * len(ps), [alpha] * len(ps)
    going = True
    for rank, i in enumerate(order):
        levels[i] = alpha / (len(ps) - rank)
        if going and ps[i] <= levels[i]:
            rejected[i] = True
        else:
            going = False
    return rejected, levels


def decide(comparisons: list[Comparison], alpha: float) -> None:
    """Verdicts of one family (a claim's comparisons): passes by each comparison's p_pass
    at alpha, failures by Holm over the family's p_fail. Gated comparisons are not
    evaluable and stay out of the family; their `ungated` verdict is decided in the family
    of every comparison, as if no run were gated."""
    for key, fam in (("ungated", comparisons), ("verdict", [c for c in comparisons if not c.gated])):
        measured = [c for c in fam if c.mean is not None]
        rej, lev = holm([c.p_fail for c in measured], alpha)
        for c, r, lv in zip(measured, rej, lev):
            v = FAIL if r else PASS if (not c.only_fails and c.p_pass <= alpha) else INCONCLUSIVE
            setattr(c, key, v)
            if key == "verdict":
                c.fail_level = lv
        for c in fam:
            if c.mean is None:
                setattr(c, key, NOT_EVALUABLE)
    for c in comparisons:
        if c.gated:
            c.verdict = NOT_EVALUABLE


def judge(comparisons: list[Comparison], cfg: dict) -> None:
    """Measures each comparison and decides them as one family (verdict.decide)."""
    for c in comparisons:
        measure(c, cfg)
    decide(comparisons, float(cfg["ensemble"]["alpha"]))


def all_of(verdicts: list[str]) -> str:
    """Every statement must hold: the worst verdict by fail > not evaluable > inconclusive > pass."""
    return max(verdicts, key=_RANK.__getitem__) if verdicts else NOT_EVALUABLE


def seeds_needed(c: Comparison, alpha: float, family: int) -> dict:
    """How many seeds would decide this comparison at its observed mean and scatter:
    {"pass": n or None, "fail": n or None} (None: not at any count — the point estimate is
    on the other side of the margin, or there is no scatter to scale). A pass needs
    p_pass ≤ alpha; a fail Holm's first level alpha/family."""
    out: dict = {"pass": None, "fail": None}
    if c.mean is None:
        return out
    lo, hi = c.band if c.band is not None else (None, None)
    m = c.margin
    if c.band is not None:
        d_pass = min(c.mean - lo - m, hi - m - c.mean)
        d_fail = max(lo - m - c.mean, c.mean - hi - m)
        a_fail = alpha / (2 * family)
    else:
        d_pass, d_fail, a_fail = c.mean - m, -m - c.mean, alpha / family
    by_sign = {"sign test": ("pass", "fail"), "bounded t-test": ()}.get(c.method, ())
    if c.method == "bounded t-test":
        by_sign = ("fail",) if "for the pass side" in c.sd_source else ("pass",)
    if by_sign:
        sides = [_side(c, v, c.censored.get(s)) for s, v in c.values.items()]
        # every further seed going as these did: a unanimous sign test
        if "pass" in by_sign and sides and all(s == 1 for s in sides) and not c.only_fails:
            out["pass"] = max(c.n, math.ceil(math.log2(1 / alpha)))
        if "fail" in by_sign and sides and all(s < 0 for s in sides):
            out["fail"] = max(c.n, math.ceil(math.log2(1 / a_fail)))
    if c.method not in ("t-test", "bounded t-test", "fallback") or not c.se:
        return out
    sd = c.se if c.method == "fallback" else c.se * math.sqrt(c.n)
    st = _t()
    n = np.arange(2, 201, dtype=float)
    for side, d, a in (("pass", d_pass, alpha), ("fail", d_fail, a_fail)):
        if side in by_sign or d <= 0 or (side == "pass" and c.only_fails):
            continue
        ok = d * np.sqrt(n) / sd > st.t.ppf(1 - a, n - 1)
        # beyond 200 seeds Student's t is the normal's to 1 %
        out[side] = int(n[np.argmax(ok)]) if ok.any() else \
            min(_MAX_SEEDS, math.ceil((st.norm.ppf(1 - a) * sd / d) ** 2))
    return out


@dataclass
class Part:
    """One checkable statement inside a claim: the comparisons that make it."""
    name: str
    comparisons: list[Comparison] = field(default_factory=list)
    verdict: str = NOT_EVALUABLE
    detail: str = ""
    ungated: str | None = None
    power: dict = field(default_factory=dict)   # inconclusive: seeds that would decide it
    ok_text: str = ""
    empty: str = "no runs to compare"
    alpha: float = 0.025
    affordable: int = 10
    explain: bool = True                        # False: verdicts only (the calibration's draws)

    def finish(self, cfg: dict, ok_text: str, empty: str = "no runs to compare") -> "Part":
        """Measures and decides this part as a family of its own; verdict_of decides it
        again within its claim's family."""
        self.ok_text, self.empty = ok_text, empty
        self.alpha = float(cfg["ensemble"]["alpha"])
        self.affordable = int(cfg["ensemble"].get("affordable_seeds", 10))
        judge(self.comparisons, cfg)
        self.conclude(len(self.comparisons))
        return self

    def conclude(self, family: int) -> None:
        """The part's verdict, detail and power from its comparisons' verdicts."""
        main = [c for c in self.comparisons if not c.only_fails]
        if not main:
            self.verdict, self.detail = NOT_EVALUABLE, self.detail or self.empty
            return
        objections = [c for c in self.comparisons if c.only_fails and c.verdict in (FAIL, NOT_EVALUABLE)]
        self.verdict = all_of([c.verdict for c in main + objections])
        self.ungated = all_of([c.ungated for c in main] + [c.ungated for c in self.comparisons
                                                            if c.only_fails and c.ungated == FAIL])
        if not self.explain:
            return
        bad = [c for c in main + objections if c.verdict == self.verdict and c.verdict != PASS]
        counts = {v: sum(1 for c in main if c.verdict == v) for v in VERDICTS}
        head = ", ".join(f"{n} {v}" for v, n in counts.items() if n)
        if self.verdict == PASS:
            self.detail = f"{self.ok_text} ({head} of {len(main)} comparisons)"
        else:
            self.detail = f"{head} of {len(main)} comparisons; " + "; ".join(c.text() for c in bad[:4]) \
                + (f"; … {len(bad) - 4} more" if len(bad) > 4 else "")
        self.power = {}
        if self.verdict == INCONCLUSIVE:
            self.power = self._power(family)
            self.detail += "; " + self.power["text"]
        contra = [c for c in main if c.against() and c.verdict != FAIL]
        if contra:
            self.detail += "; point estimates against the paper: " + "; ".join(
                f"{c.label} {c.mean:.3g}" for c in contra[:4]) + (f"; … {len(contra) - 4} more" if len(contra) > 4 else "")

    def _power(self, family: int) -> dict:
        """Seeds that would decide this inconclusive part at the observed effects and
        scatters: a pass needs every statement to pass, a fail one comparison to fail."""
        main = [c for c in self.comparisons if not c.only_fails]
        need = {id(c): seeds_needed(c, self.alpha, family) for c in self.comparisons}
        open_main = [c for c in main if c.verdict != PASS]
        n_pass = None if any(need[id(c)]["pass"] is None for c in open_main) else \
            max([need[id(c)]["pass"] for c in open_main], default=None)
        fails = [need[id(c)]["fail"] for c in self.comparisons if need[id(c)]["fail"] is not None]
        n_fail = min(fails) if fails else None

        def say(n, what):
            if n is None:
                return f"no seed count would make it {what} at the observed effect and scatter"
            if n > self.affordable:
                return f"{what} needs {n if n < _MAX_SEEDS else f'≥ {_MAX_SEEDS}'} seeds (not affordable: > {self.affordable})"
            return f"{what} needs {n} seeds"
        return {"pass_seeds": n_pass, "fail_seeds": n_fail,
                "text": f"power: {say(n_pass, 'pass')}; {say(n_fail, 'fail')}"}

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
    family: int = 0                      # comparisons in the claim's Holm family


def verdict_of(cid: str, parts: list[Part], numbers: dict, ours: str) -> Verdict:
    """The claim's verdict from its parts, decided as one family (verdict.decide), with the
    runs, gates and seed agreement they used."""
    comps = [c for p in parts for c in p.comparisons]
    if comps:
        decide(comps, min(p.alpha for p in parts if p.comparisons))
        for p in parts:
            if p.comparisons:
                p.conclude(len(comps))
    runs = sorted({r for c in comps for r in c.runs})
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
                   seeds_agree(parts, every_step=False), ungated, len(comps))


def mean_of(xs) -> float | None:
    xs = [x for x in xs if x is not None and math.isfinite(x)]
    return float(np.mean(xs)) if xs else None
