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
from analysis.claims.verdict import Comparison, NotEvaluable, Part, Verdict, mean_of, verdict_of


def _events_at(r, frac: float) -> float:
    """Crush events (every generation) up to `frac` of the run's shear displacement; at the
    end the summary's count, which C2 reads too."""
    if frac >= 1.0:
        return float(r.events)
    u = r.curve_u
    tot = np.asarray(r.s["curves"]["crush_events_total"])
    return float(tot[np.searchsorted(u, frac * u[-1], side="right") - 1])


def _second_half_share(r) -> float:
    return (r.events - _events_at(r, 0.5)) / max(r.events, 1)


def c1(E: Ensemble, cfg: dict) -> Verdict:
    c = cfg["C1"]
    share_min, fracs = c["second_half_min"], c["displacement_fractions"]
    br = E.groups(breakable_only=True)
    if not br:
        raise NotEvaluable("no breakable runs")
    pa = Part("grows with displacement")
    for g in br:
        for s in E.stresses_of(g):
            pa.comparisons.append(E.single(
                f"{g} {s:g} kPa: second-half events / final − {share_min:.0%}", "second-half share", E.cell(g, s),
                lambda r: _second_half_share(r) - share_min))
    pa.finish(cfg, f"every run adds more than {share_min:.0%} of its final crush events in the second half "
                   "of the displacement")
    pb, quiet = Part("grows with axial stress"), []
    for g in br:
        ss = E.stresses_of(g)
        for f in fracs:
            if all(_events_at(r, f) == 0 for s in ss for r in E.cell(g, s).values()):
                quiet.append(f"{g} at {f:.0%}")  # nothing crushed yet: no order to test
                continue
            pb.comparisons += E.trend(f"{g} at {f:.0%} of D", f"events per original at {f:.0%} of D",
                                      [(f"{s:g} kPa", E.cell(g, s)) for s in ss],
                                      lambda r, f=f: _events_at(r, f) / max(r.originals, 1), True)
    at = "/".join(f"{f * 100:g}" for f in fracs) + " % of the shear displacement"
    pb.finish(cfg, f"crush events per original rise with the axial stress in every group at {at}")
    share = mean_of([_second_half_share(r) for r in E.all_runs() if r.breakable])
    ours = (f"second half {share:.0%} of the final crush events (mean over breakable runs; > {share_min:.0%} "
            f"needed); stress order tested at {at}")
    v = verdict_of("C1", [pa, pb], {"second_half_share_mean": share, "not_compared_no_crush_yet": quiet}, ours)
    if quiet:  # after verdict_of, which writes the parts' details anew
        v.parts[1].detail += f"; no crush yet, so not compared: {', '.join(quiet)}"
    return v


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
    no_twice = any(r.s["crushing"].get("children_can_crush") is False for r in cell.values())
    if no_twice:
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
    # a 0 % there would read as a measurement of something that cannot happen
    twice_text = "twice not evaluable (d_lim keeps children from crushing)" if no_twice \
        else f"twice {nums['crushed_twice_fraction']:.0%}"
    ours = f"crushed {nums['crushed_fraction']:.0%}, {twice_text}"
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


def _interval(comp, offset: float) -> tuple[float, float] | None:
    """The comparison's ensemble mean ± t·SE, shifted back from its threshold to the value."""
    if comp.mean is None or comp.se is None:
        return None
    m, w = comp.mean + offset, (comp.t or 0.0) * comp.se   # identical seeds: se 0, no t
    return (m - w, m + w)


def _span(iv, fmt: str = "{:.2f}") -> str:
    return "" if iv is None else f" [{fmt.format(iv[0])}, {fmt.format(iv[1])}]"


def c14(E: Ensemble, cfg: dict) -> Verdict:
    """Where the crush events lie, pooled over the configured stresses per seed, read two ways
    (docs/claims.md, C14): literally, more than `mainly_min` of the events in the bands (the
    diagonals and the shear plane), which decides the verdict; and their enrichment over
    uniform spreading, shown beside it. With a single seed the binomial standard error of
    that seed's events (a scatter measured from the run itself) stands in for the seed
    scatter in both."""
    c = cfg["C14"]
    cells = [E.cell(c["group"], s) for s in c["sigma_kPa"] if E.cell(c["group"], s)]
    if not cells:
        raise NotEvaluable(f"no run of {c['group']} at {c['sigma_kPa']} kPa")
    per, nums, n_all = {}, {}, 0
    for seed in sorted(set().union(*cells)):
        rs = [cl[seed] for cl in cells if seed in cl]
        n = sum(r.s["crush_spatial"]["events"] for r in rs)
        if n == 0:
            continue
        obs = sum((r.s["crush_spatial"]["either"] or 0) * r.s["crush_spatial"]["events"] for r in rs) / n
        uni = sum((r.s["crush_spatial"]["uniform_either"] or 0) * r.s["crush_spatial"]["events"] for r in rs) / n
        n_all += n
        per[seed] = (rs, n, obs, uni)
        nums[f"seed {seed}"] = {"events": n, "either": obs, "uniform_either": uni, "enrichment_either": obs / uni}
    if n_all < c["min_events"] * max(1, len(per)) or not per:
        raise NotEvaluable(f"only {n_all} crush events in {c['group']} at {c['sigma_kPa']} kPa "
                           f"(< {c['min_events']} per seed)")
    runs = sorted({r.name for v in per.values() for r in v[0]})
    mainly, enrich = c["mainly_min"], c["enrichment_min"]
    frac = Comparison(f"events in the bands − {mainly:.0%}", "events in the bands",
                      {s: obs - mainly for s, (rs, n, obs, uni) in per.items()}, runs,
                      E.gated(runs, "events in the bands"))
    enr = Comparison(f"enrichment − {enrich:g}", "enrichment",
                     {s: obs / uni - enrich for s, (rs, n, obs, uni) in per.items()}, runs,
                     E.gated(runs, "enrichment"))
    # the binomial error of the pooled events; used only where there is no seed scatter (one seed)
    se_b = {s: math.sqrt(obs * (1 - obs) / n) for s, (rs, n, obs, uni) in per.items()}
    rms = lambda xs: float(np.sqrt(np.mean([x ** 2 for x in xs])))
    sd_fb = {"events in the bands": rms(se_b.values()),
             "enrichment": rms([se_b[s] / per[s][3] for s in per])}
    cfg2 = dict(cfg, ensemble=dict(cfg["ensemble"], fallback_sd={**(cfg["ensemble"].get("fallback_sd") or {}), **sd_fb}))
    pa = Part("mainly along diagonals and shear plane", [frac])
    pa.finish(cfg2, f"more than {mainly:.0%} of the crush events within the bands")
    pb = Part("enriched over uniform spreading (context)", [enr])
    pb.finish(cfg2, f"enrichment over uniform spreading above {enrich:g}")
    if len(per) == 1:
        for comp in (frac, enr):
            comp.sd_source = "binomial error of the events (one seed)"
    f_iv, e_iv = _interval(frac, mainly), _interval(enr, enrich)
    nums.update({"in_bands_interval": f_iv, "enrichment_interval": e_iv})
    f_m, e_m = frac.mean + mainly, enr.mean + enrich
    uni_m = mean_of([v[3] for v in per.values()])
    v = verdict_of("C14", [pa], nums, "")
    v.ours = (f"{f_m:.0%} of the events in the bands{_span(f_iv, '{:.0%}')} (> {mainly:.0%} decides: {pa.verdict}); "
              f"enrichment {e_m:.2f}{_span(e_iv)} over uniform {uni_m:.0%} (context: {pb.verdict}); {n_all} events")
    # shown with the claim, left out of its verdict and of the seeds' agreement
    v.parts.append(pb)
    v.reason += f"; {pb.name}: {pb.verdict}"
    # after verdict_of, which writes the parts' details anew
    pa.detail += "; the literal reading (\"mainly\" = most of the events): it decides the verdict"
    pb.detail += "; shown beside the literal reading, it does not decide the verdict"
    return v
