"""Claims on the specimen height: C10 (contraction) and C11 (final height change)."""
from __future__ import annotations

import numpy as np

from analysis.claims.ensemble import Ensemble
from analysis.claims.verdict import NotEvaluable, Part, Verdict, mean_of, verdict_of

def _contraction_mm(r) -> float:
    return -r.s["height_change"]["final_m"] * 1e3


def c10(E: Ensemble, cfg: dict) -> Verdict:
    if not E:
        raise NotEvaluable("no runs")
    pa, pb, pc = Part("all contract"), Part("more for smaller q0"), Part("more for larger stress")
    nums = {}
    for g in E.groups():
        for s in E.stresses_of(g):
            cell = E.cell(g, s)
            nums[f"{g}_s{s:g}"] = mean_of([-_contraction_mm(r) for r in cell.values()])
            pa.comparisons.append(E.single(f"{g} {s:g} kPa: contraction", "contraction", cell, _contraction_mm, unit="mm"))
    E.trend_over_groups(pb.comparisons, "contraction", _contraction_mm, False, unit="mm")
    for g in E.groups():
        pc.comparisons += E.trend(g, "contraction", [(f"{s:g} kPa", E.cell(g, s)) for s in E.stresses_of(g)],
                                  _contraction_mm, True, unit="mm")
    parts = [pa.finish(cfg, "every specimen ends lower than it started"),
             pb.finish(cfg, "contraction grows as q0 falls"), pc.finish(cfg, "contraction grows with the axial stress")]
    v = [x for x in nums.values() if x is not None]
    return verdict_of("C10", parts, {"final_height_change_mm_mean": nums},
                      f"final Δh {min(v):+.2f} … {max(v):+.2f} mm")


def _per_seed(E: Ensemble, g: str):
    cells = [E.cell(g, s) for s in E.stresses_of(g)]
    return cells if len(cells) >= 2 else None


def c11(E: Ensemble, cfg: dict) -> Verdict:
    c = cfg["C11"]
    about = cfg["tolerances"]["about_rel"]
    spread = lambda rs: float(np.ptp([r.s["height_change"]["final_m"] * 1e3 for r in rs]))
    mag = lambda rs: float(np.mean([abs(r.s["height_change"]["final_m"]) * 1e3 for r in rs]))
    nums, ours = {}, []
    pa, pb, pc = Part("similar at the strongest"), Part("about 7.2 mm at the strongest"), Part("spread at the weakest")
    sim = _per_seed(E, c["similar_group"])
    if sim:
        pa.comparisons.append(E.multi(f"{c['similar_group']}: {c['similar_max_rel_spread']:.0%} of mean |Δh| − spread",
                                      "height spread", sim, lambda rs: c["similar_max_rel_spread"] * mag(rs) - spread(rs),
                                      unit="mm"))
        lo, hi = c["similar_mm"] * (1 - about), c["similar_mm"] * (1 + about)
        pb.comparisons.append(E.multi(f"{c['similar_group']}: mean |Δh|", "height", sim, mag, band=(lo, hi), unit="mm"))
        nums[c["similar_group"]] = {"spread_mm": pa.comparisons[0].values and mean_of(
            [spread([x[s] for x in sim]) for s in pa.comparisons[0].values]),
            "mean_abs_mm": mean_of(pb.comparisons[0].values.values()), "paper_mm": c["similar_mm"], "range_mm": [lo, hi]}
        ours.append(f"{c['similar_group']} |Δh| {nums[c['similar_group']]['mean_abs_mm']:.2f} mm "
                    f"(spread {nums[c['similar_group']]['spread_mm']:.2f})")
    wk = _per_seed(E, c["spread_group"])
    if wk:
        lo, hi = c["spread_mm"] * (1 - about), c["spread_mm"] * (1 + about)
        pc.comparisons.append(E.multi(f"{c['spread_group']}: spread", "height spread", wk, spread, band=(lo, hi), unit="mm"))
        nums[c["spread_group"]] = {"spread_mm": mean_of(pc.comparisons[0].values.values()), "range_mm": [lo, hi]}
        ours.append(f"{c['spread_group']} spread {nums[c['spread_group']]['spread_mm']:.2f} mm")
    parts = [pa.finish(cfg, "final heights similar across stresses", f"{c['similar_group']} at < 2 axial stresses"),
             pb.finish(cfg, f"mean |Δh| about {c['similar_mm']:g} mm", f"{c['similar_group']} at < 2 axial stresses"),
             pc.finish(cfg, f"spread about {c['spread_mm']:g} mm", f"{c['spread_group']} at < 2 axial stresses")]
    return verdict_of("C11", parts, nums, "; ".join(ours))
