"""Claims on the contact-force fabric: C12 (anisotropy) and C13 (force magnitude)."""
from __future__ import annotations

from analysis.claims.ensemble import Ensemble
from analysis.claims.ordering import ordered_row
from analysis.claims.runs import UNBREAKABLE
from analysis.claims.verdict import NotEvaluable, Part, Verdict, mean_of, verdict_of


def _aniso(sn: dict | None, force: str, plane: str) -> float | None:
    if sn is None:
        return None
    fit = sn["anisotropy"].get(force, {}).get(plane)
    return None if fit is None else fit["a"]


def _fit(sn, force, plane):
    return None if sn is None else sn["anisotropy"].get(force, {}).get(plane)


def _has(sn: dict | None, force: str, plane: str) -> bool:
    """Whether a snapshot's summary has the rose at all (a summary made before a plane was
    added lacks its key; a fit of None is a rose measured without enough sectors)."""
    return sn is not None and plane in sn.get("anisotropy", {}).get(force, {})


def _from_z_deg(sn, force, plane) -> float | None:
    """The fitted principal direction's angle to the z-axis [deg] in a vertical projection
    (θ there is measured towards +z, so z is at 90°)."""
    fit = _fit(sn, force, plane)
    return None if fit is None or fit.get("theta_a_deg") is None or "z" not in plane \
        else abs(fit["theta_a_deg"] - 90.0)


def c12(E: Ensemble, cfg: dict) -> Verdict:
    c, res = cfg["C12"], cfg["tolerances"]["anisotropy_abs"]
    wanted = [tuple(x) for x in c["roses"]]
    # a rose no summary has is not measured (summaries predating its plane), not a failure
    roses = [(f, p) for f, p in wanted
             if any(_has(sn, f, p) for r in E.all_runs() for sn in r.s.get("snapshots", []))]
    missing = [f"{f} {p}" for f, p in wanted if (f, p) not in roses]
    if not roses:
        raise NotEvaluable("no summary has the roses " + ", ".join(missing))
    pa, pb, pc = Part("anisotropy falls during shear"), Part("lower with more crushing"), Part("identical at 0 %")
    nums, skipped, from_z = {}, [], {}
    for g in E.groups():
        for s in E.stresses_of(g):
            cell = {k: r for k, r in E.cell(g, s).items() if r.snapshot_near(0.0) and r.snapshot_near(0.2)}
            for f, p in roses:
                a0 = mean_of([_aniso(r.snapshot_near(0.0), f, p) for r in cell.values()])
                if a0 is None:
                    continue
                a1 = mean_of([_aniso(r.snapshot_near(0.2), f, p) for r in cell.values()])
                nums.setdefault(f"{g}_s{s:g}", {})[f"{f}_{p}"] = [a0, a1]
                if a0 < res:  # near-isotropic: no direction for the shear to erase
                    skipped.append(f"{g} {s:g} kPa {f} {p} (a(0 %) = {a0:.3f})")
                    continue
                from_z.setdefault(f"{f}_{p}", []).extend(_from_z_deg(r.snapshot_near(0.0), f, p) for r in cell.values())
                pa.comparisons.append(E.single(
                    f"{g} {s:g} kPa {f} {p}: a(0 %) − a(20 %)", "anisotropy drop", cell,
                    lambda r, f=f, p=p: None if None in (_aniso(r.snapshot_near(0.0), f, p), _aniso(r.snapshot_near(0.2), f, p))
                    else _aniso(r.snapshot_near(0.0), f, p) - _aniso(r.snapshot_near(0.2), f, p), margin=res))
    if not nums:
        raise NotEvaluable("no run with snapshots at 0 % and 20 % displacement")
    for s in E.sigmas():
        gs = [g for g in E.groups_at(s) if any(r.snapshot_near(0.2) for r in E.cell(g, s).values())]
        for f, p in roses:
            # more crushing = weaker group (C2): a at 20 % rises with q0
            pb.comparisons += E.trend(f"{s:g} kPa {f} {p}", "anisotropy", [(g, E.cell(g, s)) for g in gs],
                                      lambda r, f=f, p=p: _aniso(r.snapshot_near(0.2), f, p), True, res)
        ref = E.cell(UNBREAKABLE, s)
        for g in E.groups_at(s, breakable_only=True):
            if not ref:
                continue
            for f, p in roses:
                def same_a(rs, f=f, p=p):
                    fa, fb = _fit(rs[0].snapshot_near(0.0), f, p), _fit(rs[1].snapshot_near(0.0), f, p)
                    return None if fa is None or fb is None else c["identical_a_abs"] - abs(fb["a"] - fa["a"])
                def same_f0(rs, f=f, p=p):
                    fa, fb = _fit(rs[0].snapshot_near(0.0), f, p), _fit(rs[1].snapshot_near(0.0), f, p)
                    return None if fa is None or fb is None else \
                        c["identical_f0_rel"] - abs(fb["f0_N"] - fa["f0_N"]) / abs(fa["f0_N"])
                pc.comparisons.append(E.multi(f"{g} vs unbreakable {s:g} kPa {f} {p}: a", "identical a",
                                              [ref, E.cell(g, s)], same_a))
                pc.comparisons.append(E.multi(f"{g} vs unbreakable {s:g} kPa {f} {p}: f0", "identical f0",
                                              [ref, E.cell(g, s)], same_f0))
    parts = [pa.finish(cfg, f"a falls from 0 % to 20 % by more than {res:g} in every rose with a(0 %) ≥ {res:g}",
                       "every rose near-isotropic at 0 %"),
             pb.finish(cfg, "at 20 % a is lower in the groups that crush more"),
             pc.finish(cfg, "the 0 % fabric is the same for every group", "no unbreakable run to compare with")]
    drops = [v[0] - v[1] for row in nums.values() for v in row.values() if v[1] is not None]
    ours = f"a(0 %) − a(20 %) mean {mean_of(drops):+.3f} over {len(drops)} roses, {len(skipped)} skipped" if drops else ""
    # context, not a part: the paper's "±15° to the z-axis" of the 0 % roses (docs/claims.md, C12)
    zdeg = {k: mean_of(v) for k, v in from_z.items() if mean_of(v) is not None}
    if zdeg:
        lo, hi = f"{min(zdeg.values()):.0f}", f"{max(zdeg.values()):.0f}"
        ours += f"; θa(0 %) {lo if lo == hi else f'{lo}–{hi}'}° from z (paper ±15°, context)"
    if missing:
        ours += f"; {', '.join(missing)} not measured"
    v = verdict_of("C12", parts, {"anisotropy_0_20_mean": nums, "skipped_near_isotropic": skipped,
                                  "theta_a_from_z_0_deg_mean": zdeg, "roses_not_measured": missing}, ours)
    # after verdict_of, which writes the parts' details anew
    if skipped:
        v.parts[0].detail += f"; skipped as near-isotropic: {len(skipped)} roses"
    if missing:
        for part in v.parts:
            part.detail += f"; not measured (the summaries predate the plane): {', '.join(missing)}"
    return v


def c13(E: Ensemble, cfg: dict) -> Verdict:
    c = cfg["C13"]
    measure = c["measure"]
    p, nums = Part("forces between originals larger for stronger particles"), {}

    def force(r, frac):
        sn = r.snapshot_near(frac)
        v = None if sn is None else sn.get(measure)
        return None if v is None else v / r.sigma_kPa  # per kPa, so that stresses pool

    for frac in c["snapshot_fractions"]:
        for s in E.sigmas():
            gs = [g for g in E.groups_at(s) if any(force(r, frac) is not None for r in E.cell(g, s).values())]
            if len(gs) < 2:
                continue
            nums[f"{s:g} kPa, {frac:.0%}"] = {g: mean_of([force(r, frac) for r in E.cell(g, s).values()]) for g in gs}
            p.comparisons += E.trend(f"{s:g} kPa {frac:.0%}", "force", [(g, E.cell(g, s)) for g in gs],
                                     lambda r, frac=frac: force(r, frac), True, unit="N/kPa")
    if not nums:
        raise NotEvaluable(f"no axial stress with two groups having `{measure}` at the snapshots after crushing")
    p.finish(cfg, "the originals' mean normal force rises with q0")
    k = list(nums)[-1]
    ours = f"{measure} / σ at {k}: " + ordered_row(nums[k], "{:.3g}")
    return verdict_of("C13", [p], {measure + "_per_kPa_mean": nums}, ours)
