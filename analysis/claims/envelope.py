"""C9: the strength envelopes (peak τ against σ per group).

The measure is a signed curvature (analysis/metrics.py envelope_fit `quad_curvature`: the
quadratic coefficient × (stress range)² / mean peak; negative = bending down, flattening at
high stress), per seed, compared with its seed uncertainty. The RMS residual of a linear fit
to four points is not used: it cannot tell a bend from noise and accepts upward bends.
"""
from __future__ import annotations

from analysis import metrics
from analysis.claims.ensemble import Ensemble, rank_trend
from analysis.claims.runs import UNBREAKABLE
from analysis.claims.verdict import Comparison, NotEvaluable, Part, Verdict, mean_of, verdict_of


def curvature(runs) -> float | None:
    """Signed envelope curvature of one seed's runs of one group (≥ 3 stresses)."""
    if len({r.sigma_kPa for r in runs}) < 3:
        return None
    return metrics.envelope_fit([r.s["axial_stress_Pa"] for r in runs],
                                [r.s["peak"]["tau_Pa"] for r in runs])["quad_curvature"]


def c9(E: Ensemble, cfg: dict) -> Verdict:
    c = cfg["C9"]
    band = c["linear_band"]
    groups = [g for g in E.groups() if len(E.stresses_of(g)) >= 3]
    br = [g for g in groups if g != UNBREAKABLE]
    if UNBREAKABLE not in groups or not br:
        raise NotEvaluable("needs the unbreakable group and a breakable one, each at ≥ 3 axial stresses")
    cells = {g: [E.cell(g, s) for s in E.stresses_of(g)] for g in groups}
    nums = {}
    for g in groups:
        seeds = sorted(set.intersection(*(set(x) for x in cells[g])))
        nums[g] = {"curvature_per_seed": {s: curvature([x[s] for x in cells[g]]) for s in seeds}}
        nums[g]["curvature_mean"] = mean_of(nums[g]["curvature_per_seed"].values())
    pa = Part("unbreakable linear", [E.multi("unbreakable curvature", "curvature", cells[UNBREAKABLE], curvature,
                                             band=(-band, band))])
    pa.finish(cfg, f"unbreakable curvature inside ±{band:g}")
    weakest = br[0]
    pb = Part("breakable bends down", [E.multi(f"{weakest}: −curvature", "curvature", cells[weakest],
                                               lambda rs: -curvature(rs) if curvature(rs) is not None else None)])
    pb.finish(cfg, f"{weakest}'s envelope bends down")
    pc = Part("more nonlinear for smaller q0")
    # curvature rises (towards 0) as q0 rises: weaker groups bend down more; paired per seed
    # a seed measures the trend on the groups it has at every stress (Ensemble.trend)
    seeds_all = sorted(set().union(*(set(x) for g in groups for x in cells[g])))
    if len(groups) >= 2 and seeds_all:
        vals = {}
        pairs = {}
        used = []
        for s in seeds_all:
            k = {i: curvature([x[s] for x in cells[g]]) for i, g in enumerate(groups)
                 if all(s in x for x in cells[g])}
            k = {i: v for i, v in k.items() if v is not None}
            t = rank_trend(k, len(groups))
            if t is None:
                continue
            vals[s] = t
            used += [x[s] for i in k for x in cells[groups[i]]]
            for i in range(len(groups) - 1):
                if i in k and i + 1 in k:
                    pairs.setdefault((groups[i], groups[i + 1]), {})[s] = k[i + 1] - k[i]
        names = sorted({r.name for r in used})
        gated = E.gated(names, "curvature")
        pc.comparisons.append(Comparison("trend of curvature over " + " < ".join(groups), "curvature/trend",
                                         vals, names, gated))
        for (ga, gb), v in pairs.items():
            pc.comparisons.append(Comparison(f"curvature {ga} → {gb}", "curvature/pair", v, names, gated,
                                             only_fails=True))
    pc.finish(cfg, "the envelope bends down more as q0 falls")
    ours = ", ".join(f"{g} {nums[g]['curvature_mean']:+.3f}" for g in (UNBREAKABLE, weakest)
                     if nums[g]["curvature_mean"] is not None)
    return verdict_of("C9", [pa, pb, pc], {"envelopes": nums}, f"curvature {ours}")
