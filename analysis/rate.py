"""Rate independence (docs/spec.md §2.4): does halving the shear velocity change the results?

The evidence is the seed-ensemble test of analysis.protocol (`ensemble_test`, the one
definition): for each group and axial stress, the ensemble of seeds sheared at the profile's
default velocity (velocity factor 1) against the ensemble at half of it (factor 0.5), on each
measure of RATE_MEASURES as the per-run summaries give it. A measure shows "no effect" when
the difference of the ensemble means is below 2 standard errors of the difference, "differs"
when it is above, and "too few seeds" with fewer than 2 seeds on either side; no fixed
tolerance is applied, because a single run cannot tell an effect from its own scatter.

The rate figure (figures/rate_independence.py) draws the curves and reports these verdicts.
"""
from __future__ import annotations

from analysis import protocol
from analysis.manifest import Run

DEFAULT_FACTOR = 1.0
HALVED_FACTOR = 0.5
# docs/spec.md §2.4: peak and residual τ/σ, height change and crushed fraction
RATE_MEASURES = ("peak_ratio", "residual_ratio", "final_height_change_mm", "crushed_fraction")
NOT_EVALUABLE = "not evaluable"


def distinct(runs: list[Run]) -> list[Run]:
    """One run per seed (an alias is the same simulation as the run it names)."""
    out, seeds = [], set()
    for r in sorted(runs, key=lambda r: (r.seed, r.name)):
        if r.seed not in seeds:
            seeds.add(r.seed)
            out.append(r)
    return out


def _unit(unit: str) -> str:
    return "" if unit == "-" else f" {unit}"


def combine(verdicts: list[str]) -> str:
    """A group's verdict from its measures': one that differs is an effect; otherwise any
    measure without enough seeds leaves the question open."""
    if protocol.DIFFERS in verdicts:
        return protocol.DIFFERS
    if protocol.TOO_FEW in verdicts or not verdicts:
        return protocol.TOO_FEW
    return protocol.NO_EFFECT


def verdict(default: list[dict], halved: list[dict]) -> dict:
    """The ensemble test between the summaries at the default rate and at half of it (one
    summary per seed): {"verdict", "reason", "seeds": [n default, n halved], "measures": rows
    of analysis.protocol.compare for RATE_MEASURES}."""
    out = {"criterion": (f"ensemble test (analysis.protocol): {HALVED_FACTOR:g}× against {DEFAULT_FACTOR:g}× "
                         f"the default velocity; no effect when |difference of the means| < "
                         f"{protocol.NO_EFFECT_SE:g} standard errors of the difference, at least 2 seeds a side"),
           "seeds": [len(default), len(halved)], "measures": []}
    if not default or not halved:
        missing = [f"{f:g}×" for f, v in ((DEFAULT_FACTOR, default), (HALVED_FACTOR, halved)) if not v]
        return out | {"verdict": NOT_EVALUABLE, "reason": f"no {' and no '.join(missing)} run"}
    rows = protocol.compare(protocol.keyed(protocol.table(default)), protocol.keyed(protocol.table(halved)))
    rows = sorted((r for r in rows if r["measure"] in RATE_MEASURES), key=lambda r: RATE_MEASURES.index(r["measure"]))
    v = combine([r["verdict"] for r in rows])
    if v == protocol.TOO_FEW:
        reason = (f"{len(default)} seed(s) at {DEFAULT_FACTOR:g}×, {len(halved)} at {HALVED_FACTOR:g}×: "
                  f"the test needs at least 2 a side")
    else:
        reason = "; ".join(f"{r['measure']} {r['verdict']}: {r['difference']:+.3g}{_unit(r['unit'])}"
                           + (f" ({r['difference_in_se']:+.1f} se)" if r["difference_in_se"] is not None else "")
                           for r in rows)
    return out | {"verdict": v, "reason": reason, "measures": rows}


def study(runs: list[Run]) -> list[dict]:
    """Per (group, axial stress) of the given kind-'rate' runs: {"group", "sigma_kPa",
    "factors": {factor: [runs, one per seed]}, "verdict": verdict(...)}, groups in the
    order they come."""
    lacking = [r.name for r in runs if r.velocity_factor is None]
    if lacking:
        raise SystemExit(f"rate runs without a velocity_factor in the manifest: {', '.join(lacking)}")
    out = []
    for g in dict.fromkeys(r.group for r in runs):
        for s in sorted({r.sigma_kPa for r in runs if r.group == g}):
            cell = [r for r in runs if r.group == g and r.sigma_kPa == s]
            factors = {f: distinct([r for r in cell if r.velocity_factor == f])
                       for f in sorted({r.velocity_factor for r in cell})}
            by = {f: [r.summary_data() for r in rs] for f, rs in factors.items()}
            out.append({"group": g, "sigma_kPa": s, "factors": factors,
                        "verdict": verdict(by.get(DEFAULT_FACTOR, []), by.get(HALVED_FACTOR, []))})
    return out
