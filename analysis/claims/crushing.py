"""Claims on how much crushes: C1–C4, the C3/C4 tension note, and where it crushes (C14).

Counting (docs/claims.md): C1 and C2 speak of "the number of crushed particles", which Fig. 9
shows by size class, fragments included, so they count crush events of every generation; C3
and C4 give percentages "of the particles", which need a fixed denominator, the originals:
they count originals crushed (at least once / twice).
"""
from __future__ import annotations

import math

import numpy as np

from analysis import metrics
from analysis.claims.ensemble import Ensemble, group_trend_claim
from analysis.claims.verdict import NotEvaluable, Part, Verdict, mean_of, verdict_of


def _events_at_half(r) -> float:
    u = r.curve_u
    tot = np.asarray(r.s["curves"]["crush_events_total"])
    return float(tot[np.searchsorted(u, u[-1] / 2, side="right") - 1])


def c1(E: Ensemble, cfg: dict) -> Verdict:
    br = E.groups(breakable_only=True)
    if not br:
        raise NotEvaluable("no breakable runs")
    pa = Part("grows with displacement")
    for g in br:
        for s in E.stresses_of(g):
            pa.comparisons.append(E.single(
                f"{g} {s:g} kPa: (end − half)/end", "growth", E.cell(g, s),
                lambda r: (r.events - _events_at_half(r)) / max(r.events, 1), zero_fails=True))
    pa.finish(cfg, "more crush events at the end than at half the displacement in every run")
    pb = Part("grows with axial stress")
    for g in br:
        cells = [(f"{s:g} kPa", E.cell(g, s)) for s in E.stresses_of(g)]
        pb.comparisons += E.trend(g, "events per original", cells, lambda r: r.events / max(r.originals, 1), True)
    pb.finish(cfg, "crush events rise with the axial stress in every group")
    ratio = mean_of([r.events / max(_events_at_half(r), 1) for r in E.all_runs() if r.breakable])
    ours = f"events end/half {ratio:.2f}× (mean over breakable runs)" if ratio else ""
    return verdict_of("C1", [pa, pb], {}, ours)


def c2(E: Ensemble, cfg: dict) -> Verdict:
    return group_trend_claim(E, cfg, "C2", "falls as q0 rises", "events per original",
                             lambda r: r.events / max(r.originals, 1), False,
                             "crush events per original fall as q0 rises at every axial stress",
                             "events per original", breakable_only=True)


def c3(E: Ensemble, cfg: dict) -> Verdict:
    c = cfg["C3"]
    p = Part(f"more than {c['uncrushed_min'] * 100:g} % uncrushed")
    nums = {}
    for g in c["groups"]:
        for s in E.stresses_of(g):
            cell = E.cell(g, s)
            nums[f"{g}_s{s:g}"] = mean_of([1 - r.s["crushing"]["crushed_fraction"] for r in cell.values()])
            p.comparisons.append(E.single(f"{g} {s:g} kPa: uncrushed − {c['uncrushed_min']:.0%}", "uncrushed",
                                          cell, lambda r: 1 - r.s["crushing"]["crushed_fraction"] - c["uncrushed_min"]))
    if not p.comparisons:
        raise NotEvaluable(f"no runs of {', '.join(c['groups'])}")
    p.finish(cfg, f"every run of {', '.join(c['groups'])} keeps more than {c['uncrushed_min']:.0%} of the originals")
    ours = f"uncrushed {min(nums.values()):.1%} (lowest cell mean)"
    return verdict_of("C3", [p], {"uncrushed_fraction_mean": nums}, ours)


def c4(E: Ensemble, cfg: dict) -> Verdict:
    c = cfg["C4"]
    about = cfg["tolerances"]["about_rel"]
    cell = E.cell(c["group"], c["sigma_kPa"])
    if not cell:
        raise NotEvaluable(f"no run {c['group']} at {c['sigma_kPa']} kPa")
    frac = lambda r: r.s["crushing"]["crushed_fraction"]
    twice = lambda r: r.s["crushing"]["crushed_twice_fraction"]
    pa = Part("almost all crushed", [E.single(f"crushed − {c['crushed_min']:.0%}", "crushed", cell,
                                              lambda r: frac(r) - c["crushed_min"])])
    pa.finish(cfg, f"at least {c['crushed_min']:.0%} of the originals crushed")
    lo, hi = c["twice_about"] * (1 - about), c["twice_about"] * (1 + about)
    nums = {"crushed_fraction": mean_of([frac(r) for r in cell.values()]),
            "crushed_twice_fraction": mean_of([twice(r) for r in cell.values()]), "twice_range": [lo, hi]}
    parts = [pa]
    if any(r.s["crushing"].get("children_can_crush") is False for r in cell.values()):
        why = "the profile's d_lim keeps the children from crushing, so nothing can crush twice"
        parts += [Part("about 20 % crushed twice", detail=why), Part("more secondary crushing at higher stress", detail=why)]
    else:
        pb = Part("about 20 % crushed twice", [E.single("crushed twice", "crushed twice", cell, twice, band=(lo, hi))])
        parts.append(pb.finish(cfg, f"crushed twice within {lo:.0%}–{hi:.0%}"))
        more = E.cell(c["group"], c["sigma_more_kPa"])
        pc = Part("more secondary crushing at higher stress")
        if more:
            nums["crushed_twice_fraction_more"] = mean_of([twice(r) for r in more.values()])
            pc.comparisons.append(E.multi(f"twice at {c['sigma_more_kPa']} − at {c['sigma_kPa']} kPa",
                                          "crushed twice", [cell, more], lambda rs: twice(rs[1]) - twice(rs[0])))
        parts.append(pc.finish(cfg, "more originals crushed twice at the higher stress",
                               f"no run {c['group']} at {c['sigma_more_kPa']} kPa"))
    ours = f"crushed {nums['crushed_fraction']:.0%}, twice {nums['crushed_twice_fraction']:.0%}"
    if "crushed_twice_fraction_more" in nums:
        ours += f" ({nums['crushed_twice_fraction_more']:.0%} at {c['sigma_more_kPa']} kPa)"
    return verdict_of("C4", parts, nums, ours)


def tension(E: Ensemble, cfg: dict) -> list[dict]:
    """docs/spec.md §4 note: what the crushed fraction of the weakest group implies, by Weibull
    survival, for the stronger groups at the same axial stress had their stress histories
    been the same; against the measured fractions (ensemble means)."""
    c = cfg["C4"]
    out = []
    for s in E.sigmas():
        ref = E.cell(c["group"], s)
        if not ref:
            continue
        f_ref = mean_of([r.s["crushing"]["crushed_fraction"] for r in ref.values()])
        r0 = next(iter(ref.values()))
        m = r0.s.get("weibull_modulus") or 3.3
        for g in c["tension_groups"]:
            cell = E.cell(g, s)
            if not cell:
                continue
            r = next(iter(cell.values()))
            b = metrics.expected_crushed_fraction_bounds(f_ref, r0.q0_MPa, r.q0_MPa, m)
            meas = mean_of([x.s["crushing"]["crushed_fraction"] for x in cell.values()])
            out.append({"sigma_kPa": s, "group": g, "reference": c["group"], "reference_fraction": f_ref,
                        "k": b["k"], "linear_bound": b["linear"], "jensen_bound": b["jensen"],
                        "measured": meas, "below_bound": meas < b["jensen"], "seeds": len(cell)})
    return out


def _binomial_z(alpha: float) -> float:
    from scipy import stats
    return float(stats.norm.ppf(1 - alpha))


def c14(E: Ensemble, cfg: dict) -> Verdict:
    """Enrichment of crush events in the diagonal/shear-plane bands over uniform spreading,
    pooled over the configured stresses per seed. The statistic per seed is enrichment −
    enrichment_min; with a single seed the binomial standard error of the pooled events (a
    scatter measured from the run itself) stands in for the seed scatter."""
    c = cfg["C14"]
    cells = [E.cell(c["group"], s) for s in c["sigma_kPa"] if E.cell(c["group"], s)]
    if not cells:
        raise NotEvaluable(f"no run of {c['group']} at {c['sigma_kPa']} kPa")
    seeds = sorted(set().union(*cells))
    per, binom_se, nums, n_all = {}, {}, {}, 0
    for seed in seeds:
        rs = [cl[seed] for cl in cells if seed in cl]
        n = sum(r.s["crush_spatial"]["events"] for r in rs)
        if n == 0:
            continue
        obs = sum((r.s["crush_spatial"]["either"] or 0) * r.s["crush_spatial"]["events"] for r in rs) / n
        uni = sum((r.s["crush_spatial"]["uniform_either"] or 0) * r.s["crush_spatial"]["events"] for r in rs) / n
        n_all += n
        per[seed] = (rs, n, obs, uni)
    if n_all < c["min_events"] * max(1, len(per)) or not per:
        raise NotEvaluable(f"{n_all} crush events in {c['group']} at {c['sigma_kPa']} kPa "
                           f"(< {c['min_events']} per seed)")
    comp = E.single("enrichment − 1", "enrichment", {s: v[0][0] for s, v in per.items()}, lambda r: None)
    comp.values = {s: obs / uni - c["enrichment_min"] for s, (rs, n, obs, uni) in per.items()}
    comp.runs = sorted({r.name for v in per.values() for r in v[0]})
    comp.gated = E.gated(comp.runs, comp.quantity)
    for s, (rs, n, obs, uni) in per.items():
        binom_se[s] = math.sqrt(obs * (1 - obs) / n) / uni
        nums[f"seed {s}"] = {"events": n, "either": obs, "uniform_either": uni, "enrichment_either": obs / uni}
    # single seed: the binomial error of that seed's events is the fallback scatter
    sd_fb = {"enrichment": float(np.sqrt(np.mean([v ** 2 for v in binom_se.values()]))) * math.sqrt(1)}
    cfg2 = dict(cfg, ensemble=dict(cfg["ensemble"], fallback_sd={**(cfg["ensemble"].get("fallback_sd") or {}), **sd_fb}))
    p = Part("mainly along diagonals and shear plane", [comp])
    p.finish(cfg2, f"enrichment over uniform spreading above {c['enrichment_min']:g}")
    if len(per) == 1:
        p.comparisons[0].sd_source = "binomial error of the events (one seed)"
    e = comp.mean + c["enrichment_min"]
    z = (comp.t or _binomial_z(cfg["ensemble"]["alpha"])) * (comp.se or 0)
    obs_m = mean_of([v[2] for v in per.values()])
    uni_m = mean_of([v[3] for v in per.values()])
    nums["enrichment_interval"] = [e - z, e + z]
    ours = f"enrichment {e:.2f} [{e - z:.2f}, {e + z:.2f}] ({obs_m:.0%} in the bands, uniform {uni_m:.0%}; {n_all} events)"
    return verdict_of("C14", [p], nums, ours)
