#!/usr/bin/python3
"""Rate independence (issue 6, SPEC §2.4): the manifest's kind 'rate' runs, one row of panels
per group and axial stress, τ/σ, height change and crushed originals against displacement for
each velocity factor; peak and residual τ/σ per factor with their change against the default
rate (factor 1), and the SPEC §2.4 verdict "peak and residual τ/σ change by < 2 % when the
rate is halved" per group. Writes rate_independence.{png,pdf,caption.md,json}.

τ is the series' shear_stress_nominal (force on the upper half, SPEC §2.4's τ). Where the
result has shear_stress_lower_box (the stress carried across the shear plane) it is drawn
dashed beside it and its numbers are reported too: local damping on absolute velocities adds
a rate-dependent drag to the upper-box force (README, "Known physics caveat").
"""
from __future__ import annotations

import math
import re
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from analysis import metrics  # noqa: E402
from figures import common, style  # noqa: E402

STEM = "rate_independence"
TOLERANCE = 0.02        # SPEC §2.4: peak and residual τ/σ change by < 2 % when the rate is halved
DEFAULT_FACTOR = 1.0
HALVED_FACTOR = 0.5
LOWER = "shear_stress_lower_box"
FACTOR_COLOURS = {0.5: "#1f77b4", 1.0: "#000000", 2.0: "#d62728"}


def factor_colour(f: float) -> str:
    return FACTOR_COLOURS.get(f, "#7f7f7f")


def velocity_factor(run: common.Run, manifest: common.Manifest) -> float:
    """The run's velocity factor: the manifest's `velocity_factor`, else its name (`_x0.5`)."""
    f = common.entry(manifest, run).get("velocity_factor")
    if f is None:
        m = re.search(r"_x([0-9.]+)$", run.name)
        if not m:
            raise SystemExit(f"{manifest.path}: rate run {run.name} has no velocity_factor")
        f = m.group(1)
    return float(f)


def verdict(numbers: dict[float, dict | None], tol: float = TOLERANCE) -> dict:
    """SPEC §2.4 on one group: the relative change of peak and residual τ/σ from the default
    rate (factor 1) to half of it (factor 0.5); pass when both are below tol in magnitude.
    numbers: {factor: {"peak": .., "residual": ..} or None}."""
    ref, half = numbers.get(DEFAULT_FACTOR), numbers.get(HALVED_FACTOR)
    out = {"criterion": f"|Δ peak τ/σ| and |Δ residual τ/σ| < {tol:.0%} from {DEFAULT_FACTOR:g}× to "
                        f"{HALVED_FACTOR:g}× the default rate", "tolerance": tol,
           "peak_change": None, "residual_change": None}
    if ref is None or half is None:
        missing = [f"{f:g}×" for f, v in ((DEFAULT_FACTOR, ref), (HALVED_FACTOR, half)) if v is None]
        return out | {"verdict": "not evaluable", "reason": f"no {' and no '.join(missing)} run"}
    dp = common.rel_change(half["peak"], ref["peak"])
    dr = common.rel_change(half["residual"], ref["residual"])
    out.update(peak_change=dp, residual_change=dr)
    if dp is None or dr is None:
        return out | {"verdict": "not evaluable", "reason": "default-rate value is zero"}
    ok = abs(dp) < tol and abs(dr) < tol
    return out | {"verdict": "pass" if ok else "fail",
                  "reason": f"peak {common.pct(dp)}, residual {common.pct(dr)}; limit ±{100 * tol:g} %"}


def study(manifest: common.Manifest, runs: list[common.Run]) -> list[dict]:
    """One dict per (group, axial stress): its runs by factor, the numbers and the verdicts."""
    out = []
    for g in common.groups(runs):
        for s in common.sigmas([r for r in runs if r.group == g]):
            members = sorted((r for r in runs if r.group == g and r.sigma_kPa == s),
                             key=lambda r: velocity_factor(r, manifest))
            rates, upper, lower = [], {}, {}
            for r in members:
                f = velocity_factor(r, manifest)
                up, lo = common.ratio_numbers(r, manifest), common.ratio_numbers(r, manifest, LOWER)
                upper[f], lower[f] = up, lo
                rates.append({"run": r.name, "factor": f, "shear_velocity_mm_s": r.shear_velocity_mm_s,
                              "alias_of": common.entry(manifest, r).get("alias_of"),
                              "inertial_number_max": common.inertial_number(r.load())[1],
                              "damping_work_fraction": metrics.damping_work_fraction(r.load().crushing_summary),
                              "upper_box": up, "lower_box": lo})
            for row in rates:
                for key, nums in (("upper_box", upper), ("lower_box", lower)):
                    ref = nums.get(DEFAULT_FACTOR)
                    if row[key] is not None:
                        row[key]["peak_change"] = common.rel_change(row[key]["peak"], ref and ref["peak"])
                        row[key]["residual_change"] = common.rel_change(row[key]["residual"], ref and ref["residual"])
            has_lower = all(v is not None for v in lower.values())
            out.append({"group": g, "sigma_kPa": s, "runs": members, "rates": rates,
                        "verdict": verdict(upper),
                        "lower_box_verdict": verdict(lower) if has_lower else None})
    return out


def _clean(x):
    """JSON-safe copy: NaN/inf become None."""
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_clean(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def json_table(manifest: common.Manifest, groups: list[dict], status: str) -> dict:
    return _clean({"profile": manifest.profile, "commit": manifest.commit, "status": status,
                   "tolerance": TOLERANCE, "default_factor": DEFAULT_FACTOR, "halved_factor": HALVED_FACTOR,
                   "stress_ratio": "shear_stress_nominal / target axial stress (upper box); "
                                   "lower_box: shear_stress_lower_box / target axial stress",
                   "groups": [{k: v for k, v in g.items() if k != "runs"} for g in groups]})


def caption_tables(groups: list[dict]) -> str:
    def val(d, k, f="{:.3f}"):
        return "–" if d is None or d.get(k) is None else f.format(d[k])

    t = ["| group | σn (kPa) | rate | v (mm/s) | I max | damping work / wall work | peak τ/σ | Δ peak | "
         "residual τ/σ | Δ residual | lower box: peak | Δ | residual | Δ |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for g in groups:
        for row in g["rates"]:
            up, lo = row["upper_box"], row["lower_box"]
            t.append(f"| {g['group']} | {g['sigma_kPa']:g} | {row['factor']:g}× | "
                     f"{common._fmt(row['shear_velocity_mm_s'], '{:g}')} | {common._fmt(row['inertial_number_max'])} | "
                     f"{common.pct(row['damping_work_fraction'], '{:.1f} %')} | {val(up, 'peak')} | {common.pct(up and up.get('peak_change'))} | {val(up, 'residual')} | "
                     f"{common.pct(up and up.get('residual_change'))} | {val(lo, 'peak')} | "
                     f"{common.pct(lo and lo.get('peak_change'))} | {val(lo, 'residual')} | "
                     f"{common.pct(lo and lo.get('residual_change'))} |")
    v = ["| group | σn (kPa) | τ (SPEC §2.4: upper box) | verdict | lower box (drag-free) |", "|---|---|---|---|---|"]
    for g in groups:
        lv = g["lower_box_verdict"]
        lo = "not in the result files" if lv is None else f"{lv['verdict']}: {lv['reason']}"
        v.append(f"| {g['group']} | {g['sigma_kPa']:g} | {g['verdict']['reason']} | **{g['verdict']['verdict']}** | {lo} |")
    return ("Peak and residual τ/σ per rate, changes relative to the default rate (1×):\n\n" + "\n".join(t)
            + f"\n\nSPEC §2.4 verdict (default rate halved: 1× → 0.5×, limit ±{100 * TOLERANCE:g} % on both):\n\n"
            + "\n".join(v))


def draw(manifest: common.Manifest, groups: list[dict]):
    import matplotlib.pyplot as plt
    n = len(groups)
    fig, axes = plt.subplots(n, 3, figsize=(7.6, 2.55 * n + 0.5), squeeze=False)
    any_lower = False
    for i, g in enumerate(groups):
        ax_t, ax_h, ax_c = axes[i]
        where = f"{style.group_label(g['group'])}, {style.sigma_label(g['sigma_kPa'])}"
        crushing = False
        for r, row in zip(g["runs"], g["rates"]):
            res, f = r.load(), row["factor"]
            c = factor_colour(f)
            lab = f"{f:g}× ({common._fmt(row['shear_velocity_mm_s'], '{:g}')} mm/s)"
            ax_t.plot(*common.stress_ratio_curve(res), color=c, label=lab)
            if LOWER in res.series:
                any_lower = True
                ax_t.plot(*common.stress_ratio_curve(res, LOWER), color=c, linestyle="--", linewidth=0.9)
            ax_h.plot(*common.curve(res, "height_change", 1e3), color=c, label=lab)
            u, n_c = common.crushed_originals_curve(res)
            crushing |= bool(n_c.any()) or not res.unbreakable
            ax_c.plot(u, n_c, color=c, label=lab)
        vd = g["verdict"]
        text = (f"halved: peak {common.pct(vd['peak_change'], '{:+.1f} %')}, "
                f"residual {common.pct(vd['residual_change'], '{:+.1f} %')}\n→ {vd['verdict']}")
        ax_t.text(0.97, 0.05, text, transform=ax_t.transAxes, ha="right", va="bottom", fontsize=6.5,
                  bbox=dict(boxstyle="round,pad=0.25", facecolor="white", edgecolor="#bbbbbb", alpha=0.9))
        style.panel_title(ax_t, 3 * i, f"τ/σ, {where}", fontsize=7.5)
        style.panel_title(ax_h, 3 * i + 1, "height change", fontsize=7.5)
        style.panel_title(ax_c, 3 * i + 2, "originals crushed", fontsize=7.5)
        ax_t.set_ylabel("$\\tau/\\sigma_n$")
        ax_h.set_ylabel("height change (mm)")
        ax_c.set_ylabel("crushed originals")
        ax_h.axhline(0.0, color="#888888", linewidth=0.6, zorder=0)
        if not crushing:
            ax_c.text(0.5, 0.5, "unbreakable: no crushing", transform=ax_c.transAxes, ha="center",
                      va="center", color="#555555", fontsize=7)
            ax_c.set_ylim(0, 1)
            ax_c.set_yticks([0])
        for ax in axes[i]:
            ax.set_xlabel("shear displacement (mm)")
            ax.set_xlim(left=0)
        ax_t.set_ylim(bottom=0)
        if crushing:
            ax_c.set_ylim(bottom=0)
    if any_lower:   # line-style key, in the figure legend after the rates
        axes[0, 0].plot([], [], color="#444444", label="solid: upper box (τ)")
        axes[0, 0].plot([], [], color="#444444", linestyle="--", linewidth=0.9, label="dashed: lower box")
    fig.tight_layout()
    common.figure_legend(fig, list(axes.ravel()))
    return fig


CAPTION = ("Rate independence (SPEC §2.4): each row one group at one axial stress, sheared from the "
           "same specimen at the default shear velocity (1×), half of it and twice it. Panels: stress "
           "ratio τ/σn (τ the horizontal force on the upper half over the nominal area, solid{lower}); "
           "height change; originals crushed (series crush_events[:, 0]). {peak} Residual: the mean over "
           "the last {res:g} % of the displacement (`analysis.residual_fraction`), as in the summaries. "
           "The criterion: peak and residual τ/σ change by less than {tol:g} % when the default rate is "
           "halved. {verdicts} The table is also in `{stem}.json`.")


def main(argv=None) -> None:
    args = common.parser(__doc__.splitlines()[0]).parse_args(argv)
    m = common.load_manifest(args.manifest)
    runs = common.select(m, kind="rate")
    args.out_dir.mkdir(parents=True, exist_ok=True)
    if not runs:
        common.not_run_figure(args, STEM, "Rate independence (SPEC §2.4)", "the manifest has no runs of kind 'rate'",
                              "Rate independence (SPEC §2.4): not run in this profile (no runs of kind "
                              "'rate' in the manifest; config key `rate.enabled`).", m)
        common.write_json(args.out_dir, STEM, json_table(m, [], "not run"))
        return
    groups = study(m, runs)
    lower = any(LOWER in r.load().series for r in runs)
    verdicts = " ".join(
        f"{g['group']} at {g['sigma_kPa']:g} kPa: **{g['verdict']['verdict']}** ({g['verdict']['reason']})"
        + (" — the default velocity of this profile is not quasi-static by this test and would have to be "
           "lowered." if g["verdict"]["verdict"] == "fail" else "") + "."
        for g in groups)
    lower_text = ("; dashed: shear_stress_lower_box, the stress carried across the shear plane to the lower "
                  "box, without local damping's rate-dependent drag on the moving upper half (README, "
                  "'Known physics caveat'); its numbers are in the table for comparison, the verdict is on τ"
                  if lower else "; the result files have no shear_stress_lower_box column")
    params = common.analysis_params(m)
    caption = CAPTION.format(lower=lower_text, peak=common.peak_note(m),
                             res=100 * float(params.get("residual_fraction", 0.1)), tol=100 * TOLERANCE,
                             verdicts=verdicts, stem=STEM)
    fig = draw(m, groups)
    used = [r for g in groups for r in g["runs"]]
    common.finish(fig, args, STEM, caption, used, m, caption_tables(groups))
    common.write_json(args.out_dir, STEM, json_table(m, groups, "run"))


if __name__ == "__main__":
    main()
