"""Claims on the shear curves and the onset of crushing: C5–C8.

The crushing onset is the collective one (analysis/metrics.py collective_onset); a run in
which it never came counts as crushing after the end of the test (its total displacement),
and a curve that never leaves the unbreakable one separates at the end.
"""
from __future__ import annotations

from analysis import metrics
from analysis.claims.ensemble import Ensemble, censored_side, group_trend_claim, top_row
from analysis.claims.ordering import ordered_row
from analysis.claims.runs import UNBREAKABLE
from analysis.claims.verdict import NotEvaluable, Part, Verdict, mean_of, verdict_of


def separation(r, ref, cfg: dict) -> float | None:
    """Where run r's smoothed curve leaves the unbreakable one of its seed and stress [m]
    (C5's definition); the total displacement if it never does."""
    c = cfg["C5"]
    sep = metrics.separation_displacement(
        ref.curve_u, ref.s["curves"]["shear_stress_Pa"], r.curve_u, r.s["curves"]["shear_stress_Pa"],
        c["overlap_tol_ratio"] * r.sigma_kPa * 1e3, cfg["analysis"]["smooth_mm"] * 1e-3, c["persist_mm"] * 1e-3)
    return r.total_displacement if sep is None else sep


def separation_censor(r, ref, cfg: dict) -> int | None:
    """A separation at a bound of what the curves can show: +1 if the curves never part
    (the true separation lies after the end), -1 if they part within the displacement
    resolution of the start (it lies at or before it), None if measured."""
    u = separation(r, ref, cfg)
    floor = float(r.curve_u[0]) + cfg["tolerances"]["displacement_abs_mm"] * 1e-3
    return 1 if u >= r.total_displacement else -1 if u <= floor else None


def _onset(r) -> float:
    return r.total_displacement if r.onset is None else r.onset


def onset_censor(r) -> int | None:
    """+1 when the collective onset never came (it lies after the end of the test)."""
    return 1 if r.onset is None else None


def _gap_censor(rs, ref, cfg: dict) -> int | None:
    """Side of close·D − |separation − onset| when either is at a bound."""
    d = censored_side([(separation_censor(rs[0], ref, cfg), 1.0), (onset_censor(rs[0]), -1.0)])
    if d is None:
        return None
    gap = separation(rs[0], ref, cfg) - _onset(rs[0])
    # |gap| can only grow when the bound pushes gap away from zero
    return -1 if (d == 1 and gap >= 0) or (d == -1 and gap <= 0) else 0


def _sep_cells(E: Ensemble, g: str, s: float) -> list:
    return [E.cell(g, s), E.cell(UNBREAKABLE, s)]


def c5(E: Ensemble, cfg: dict) -> Verdict:
    c, t = cfg["C5"], cfg["tolerances"]
    res = t["displacement_abs_mm"]
    close = t["close_fraction_of_displacement"]
    pa, pb, pc = Part("coincide early"), Part("separate where crushing starts"), Part("weaker separate earlier")
    nums = {}
    for s in E.sigmas():
        gs = E.groups_at(s, breakable_only=True)
        if not E.cell(UNBREAKABLE, s) or not gs:
            continue
        row = {}
        for g in gs:
            cells = _sep_cells(E, g, s)
            sep_mm = lambda rs: separation(rs[0], rs[1], cfg) * 1e3
            row[g] = {"separation_mm": mean_of([separation(r, E.cell(UNBREAKABLE, s)[k], cfg) * 1e3
                                                for k, r in E.cell(g, s).items() if k in E.cell(UNBREAKABLE, s)]),
                      "onset_mm": mean_of([_onset(r) * 1e3 for r in E.cell(g, s).values()])}
            pa.comparisons.append(E.multi(f"{g} {s:g} kPa: separation − {c['early_fraction']:.0%} of D", "separation",
                                          cells, lambda rs: sep_mm(rs) - c["early_fraction"] * rs[0].total_displacement * 1e3,
                                          lambda rs: separation_censor(rs[0], rs[1], cfg), margin=res, unit="mm"))
            pb.comparisons.append(E.multi(f"{g} {s:g} kPa: {close:.0%} of D − |separation − onset|", "separation−onset",
                                          cells, lambda rs: close * rs[0].total_displacement * 1e3
                                          - abs(sep_mm(rs) - _onset(rs[0]) * 1e3),
                                          lambda rs: _gap_censor(rs, rs[1], cfg), margin=res, unit="mm"))
        pc.comparisons += E.trend(f"{s:g} kPa", "separation", [(g, _sep_cells(E, g, s)[0]) for g in gs],
                                  lambda r: separation(r, E.cell(UNBREAKABLE, s)[r.seed], cfg) * 1e3
                                  if r.seed in E.cell(UNBREAKABLE, s) else None, True, res, "mm",
                                  lambda r: separation_censor(r, E.cell(UNBREAKABLE, s)[r.seed], cfg))
        nums[f"{s:g} kPa"] = row
    if not nums:
        raise NotEvaluable("no axial stress with an unbreakable and a breakable run")
    parts = [pa.finish(cfg, f"no curve separates in the first {c['early_fraction']:.0%} of the shear"),
             pb.finish(cfg, f"each separation within {close:.0%} of the displacement of the crushing onset"),
             pc.finish(cfg, "separation displacement rises with q0")]
    seps = [v["separation_mm"] for row in nums.values() for v in row.values() if v["separation_mm"] is not None]
    ons = [v["onset_mm"] for row in nums.values() for v in row.values() if v["onset_mm"] is not None]
    ours = (f"separation {min(seps):.2f}–{max(seps):.2f} mm, onset {min(ons):.2f}–{max(ons):.2f} mm"
            if seps and ons else "")
    return verdict_of("C5", parts, {"separation": nums}, ours)


def c6(E: Ensemble, cfg: dict) -> Verdict:
    v = group_trend_claim(E, cfg, "C6", "peak falls with q0", "peak ratio", lambda r: r.s["peak"]["ratio"], True,
                          "peak τ/σ rises with q0 (unbreakable highest) at every axial stress", "peak τ/σ")
    s0, row = top_row(v.numbers["peak_ratio_mean"])
    v.ours = f"peak τ/σ at {s0}: " + ordered_row(row, "{:.3f}")
    return v


def c7(E: Ensemble, cfg: dict) -> Verdict:
    close = cfg["tolerances"]["close_fraction_of_displacement"]
    res = cfg["tolerances"]["displacement_abs_mm"]
    p, nums = Part("onset close to peak"), {}
    for g in E.groups(breakable_only=True):
        for s in E.stresses_of(g):
            cell = {k: r for k, r in E.cell(g, s).items() if r.onset is not None}
            if not cell:
                continue
            nums[f"{g}_s{s:g}"] = {
                "onset_mm": mean_of([r.onset * 1e3 for r in cell.values()]),
                "peak_mm": mean_of([r.s["peak"]["displacement_m"] * 1e3 for r in cell.values()]),
                "first_event_mm": mean_of([(r.s["crushing"].get("first_event_displacement_m") or 0) * 1e3
                                           for r in cell.values()]),
                "first_step_events": mean_of([r.s["crushing"].get("first_step_events") for r in cell.values()])}
            p.comparisons.append(E.single(f"{g} {s:g} kPa: {close:.0%} of D − |onset − peak|", "onset−peak", cell,
                                          lambda r: (close * r.total_displacement - abs(r.onset - r.s["peak"]["displacement_m"])) * 1e3,
                                          margin=res, unit="mm"))
    if not p.comparisons:
        raise NotEvaluable("no breakable run reached the collective crushing onset")
    p.finish(cfg, f"every onset within {close:.0%} of the displacement of its peak")
    gaps = [abs(v["onset_mm"] - v["peak_mm"]) for v in nums.values()]
    ours = f"|onset − peak| median {sorted(gaps)[len(gaps) // 2]:.2f} mm (max {max(gaps):.2f})"
    return verdict_of("C7", [p], {"runs": nums}, ours)


def c8(E: Ensemble, cfg: dict) -> Verdict:
    res = cfg["tolerances"]["displacement_abs_mm"]
    pa, pb, nums = Part("onset earlier at higher stress"), Part("overlap shorter at higher stress"), {}
    for g in E.groups(breakable_only=True):
        ss = E.stresses_of(g)
        if len(ss) < 2:
            continue
        nums[g] = {f"{s:g} kPa": mean_of([_onset(r) * 1e3 for r in E.cell(g, s).values()]) for s in ss}
        pa.comparisons += E.trend(g, "onset", [(f"{s:g} kPa", E.cell(g, s)) for s in ss],
                                  lambda r: _onset(r) * 1e3, False, res, "mm", onset_censor)
        # C5's separations: "the overlapping part of the shear curves was reduced"
        ss_u = [s for s in ss if E.cell(UNBREAKABLE, s)]
        pb.comparisons += E.trend(g, "separation", [(f"{s:g} kPa", E.cell(g, s)) for s in ss_u],
                                  lambda r: separation(r, E.cell(UNBREAKABLE, r.sigma_kPa)[r.seed], cfg) * 1e3
                                  if r.seed in E.cell(UNBREAKABLE, r.sigma_kPa) else None, False, res, "mm",
                                  lambda r: separation_censor(r, E.cell(UNBREAKABLE, r.sigma_kPa)[r.seed], cfg))
    if not nums:
        raise NotEvaluable("no breakable group at two axial stresses")
    parts = [pa.finish(cfg, "crushing onset falls as the axial stress rises in every group"),
             pb.finish(cfg, "the curves leave the unbreakable one earlier as the axial stress rises",
                       "no unbreakable runs to separate from")]
    g0 = list(nums)[-1]
    ours = f"onset {g0}: " + " → ".join(f"{v:.2f}" for v in nums[g0].values()) + " mm (" + ", ".join(nums[g0]) + ")"
    return verdict_of("C8", parts, {"onset_mm_mean": nums}, ours)
