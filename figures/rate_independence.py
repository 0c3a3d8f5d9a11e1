#!/usr/bin/python3
"""Rate independence (docs/spec.md §2.4, "Loading rate"): the manifest's kind 'rate' runs, one row of
panels per group and axial stress, τ/σ, height change and crushed originals against
displacement for each velocity factor; peak and residual τ/σ per run (from the summaries)
and the verdict of analysis.rate — the seed-ensemble test of analysis.protocol between the
default rate (factor 1) and half of it — which this figure only draws and reports.
Writes rate_independence.{png,pdf,caption.md,json}.

τ is the series' shear_stress_nominal (force on the upper half, docs/spec.md §2.4's τ). Where
the result has shear_stress_lower_box (the stress carried across the shear plane) it is drawn
dashed beside it and its numbers are reported too: local damping on absolute velocities adds
a rate-dependent drag to the upper-box force (docs/shear.md, "Damping while shearing").
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from analysis import rate  # noqa: E402
from figures import common, style  # noqa: E402

STEM = "rate_independence"
LOWER = "shear_stress_lower_box"
FACTOR_COLOURS = {0.5: "#1f77b4", 1.0: "#000000", 2.0: "#d62728"}


def rel_change(value: float | None, ref: float | None) -> float | None:
    """(value − ref) / |ref|, None when either is missing or ref is 0."""
    if value is None or ref is None or not math.isfinite(value) or not math.isfinite(ref) or ref == 0:
        return None
    return float((value - ref) / abs(ref))


def pct(v: float | None, f: str = "{:+.2f} %") -> str:
    """A relative change as a signed percentage with a true minus ('–' when missing)."""
    return "–" if v is None else style.num(100.0 * v, f)


def factor_colour(f: float) -> str:
    return FACTOR_COLOURS.get(f, "#7f7f7f")


def run_row(r: common.Run, ref: common.Run | None) -> dict:
    """One run's numbers (its summary's) and their change against the default-rate run of the
    same seed (descriptive: the verdict is the ensemble test's)."""
    s = r.summary_data()
    row = {"run": r.name, "seed": r.seed, "factor": r.velocity_factor, "shear_velocity_mm_s": r.shear_velocity_mm_s,
           "alias_of": r.entry.get("alias_of"), "inertial_number_max": common.inertial_number(r)[1],
           "damping_work_fraction": (s.get("engine_balances") or {}).get("damping_work_fraction"),
           "upper_box": common.ratio_numbers(r), "lower_box": common.ratio_numbers(r, lower_box=True)}
    for key, lower in (("upper_box", False), ("lower_box", True)):
        base = None if ref is None else common.ratio_numbers(ref, lower_box=lower)
        if row[key] is not None:
            row[key]["peak_change"] = rel_change(row[key]["peak"], base and base["peak"])
            row[key]["residual_change"] = rel_change(row[key]["residual"], base and base["residual"])
    return row


def study(runs: list[common.Run]) -> list[dict]:
    """analysis.rate.study per (group, axial stress), with each run's row for the tables."""
    out = []
    for cell in rate.study(runs):
        members = [r for f in sorted(cell["factors"]) for r in cell["factors"][f]]
        refs = {r.seed: r for r in cell["factors"].get(rate.DEFAULT_FACTOR, [])}
        out.append(cell | {"runs": members, "rates": [run_row(r, refs.get(r.seed)) for r in members]})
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
                   "test": "analysis.rate (the ensemble test of analysis.protocol)",
                   "default_factor": rate.DEFAULT_FACTOR, "halved_factor": rate.HALVED_FACTOR,
                   "measures": list(rate.RATE_MEASURES),
                   "stress_ratio": "shear_stress_nominal / target axial stress (upper box); "
                                   "lower_box: shear_stress_lower_box / target axial stress",
                   "groups": [{k: v for k, v in g.items() if k not in ("runs", "factors")} for g in groups]})


def caption_tables(groups: list[dict]) -> str:
    def val(d, k, f="{:.3f}"):
        return "–" if d is None or d.get(k) is None else f.format(d[k])

    t = ["| group | σn (kPa) | seed | rate | v (mm/s) | I max | damping work / wall work | peak τ/σ | Δ peak | "
         "residual τ/σ | Δ residual | lower box: peak | Δ | residual | Δ |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for g in groups:
        for row in g["rates"]:
            up, lo = row["upper_box"], row["lower_box"]
            t.append(f"| {g['group']} | {g['sigma_kPa']:g} | {row['seed']} | {row['factor']:g}× | "
                     f"{common._fmt(row['shear_velocity_mm_s'], '{:g}')} | {common._fmt(row['inertial_number_max'])} | "
                     f"{pct(row['damping_work_fraction'], '{:.1f} %')} | {val(up, 'peak')} | {pct(up and up.get('peak_change'))} | {val(up, 'residual')} | "
                     f"{pct(up and up.get('residual_change'))} | {val(lo, 'peak')} | "
                     f"{pct(lo and lo.get('peak_change'))} | {val(lo, 'residual')} | "
                     f"{pct(lo and lo.get('residual_change'))} |")
    v = ["| group | σn (kPa) | measure | n 1× / 0.5× | mean 1× | mean 0.5× | difference | se | verdict |",
         "|---|---|---|---|---|---|---|---|---|"]
    for g in groups:
        vd = g["verdict"]
        for m in vd["measures"]:
            v.append(f"| {g['group']} | {g['sigma_kPa']:g} | {m['measure']} [{m['unit']}] | {m['n_a']}/{m['n_b']} | "
                     f"{common._fmt(m['mean_a'], '{:.4g}')} | {common._fmt(m['mean_b'], '{:.4g}')} | "
                     f"{common._fmt(m['difference'], '{:+.3g}')} | {common._fmt(m['se_difference'])} | {m['verdict']} |")
        v.append(f"| {g['group']} | {g['sigma_kPa']:g} | **all** | | | | | | **{vd['verdict']}** ({vd['reason']}) |")
    return ("Peak and residual τ/σ per run (the summaries'), changes relative to the default-rate run of the "
            "same seed (1×; descriptive, not the test):\n\n" + "\n".join(t)
            + "\n\nThe ensemble test (analysis.rate; default rate halved, 1× → 0.5×):\n\n" + "\n".join(v))


def draw(manifest: common.Manifest, groups: list[dict]):
    import matplotlib.pyplot as plt
    n = len(groups)
    fig, axes = plt.subplots(n, 3, figsize=(7.6, 2.55 * n + 0.5), squeeze=False)
    any_lower = False
    for i, g in enumerate(groups):
        ax_t, ax_h, ax_c = axes[i]
        where = f"{style.group_label(g['group'])}, {style.sigma_label(g['sigma_kPa'])}"
        crushing = False
        labelled = set()
        for r, row in zip(g["runs"], g["rates"]):
            res, f = r.load(), row["factor"]
            c = factor_colour(f)
            lab = f"{f:g}× ({common._fmt(row['shear_velocity_mm_s'], '{:g}')} mm/s)"
            lab, _ = (lab if lab not in labelled else None), labelled.add(lab)   # one entry per rate
            ax_t.plot(*common.stress_ratio_curve(res), color=c, label=lab)
            if LOWER in res.series:
                any_lower = True
                ax_t.plot(*common.stress_ratio_curve(res, LOWER), color=c, linestyle="--", linewidth=0.9)
            ax_h.plot(*common.curve(res, "height_change", 1e3), color=c, label=lab)
            u, n_c = common.crushed_originals_curve(res)
            crushing |= bool(n_c.any()) or not res.unbreakable
            ax_c.plot(u, n_c, color=c, label=lab)
        vd = g["verdict"]
        n_a, n_b = vd["seeds"]
        text = f"1× against 0.5×: {n_a}/{n_b} seeds\n→ {vd['verdict']}"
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


CAPTION = ("Rate independence (docs/spec.md §2.4): each row one group at one axial stress, sheared "
           "from the same specimen at the default shear velocity (1×), half of it and twice it. Panels: "
           "stress ratio τ/σn (τ the horizontal force on the upper half over the nominal area, solid{lower}); "
           "height change; originals crushed (series crush_events[:, 0]). {peak} Residual: the mean over "
           "the last {res:g} % of the displacement (`analysis.residual_fraction`), the summaries' value. "
           "The test (analysis.rate, the ensemble test of analysis.protocol): for each of {measures}, the "
           "seed-ensemble means at 1× and 0.5× show no effect when their difference is below "
           "{nse:g} standard errors of the difference; with fewer than 2 seeds a side the verdict is "
           "\"too few seeds\", never a pass. {verdicts} The table is also in `{stem}.json`.")


def main(argv=None) -> None:
    args = common.parser(__doc__.splitlines()[0]).parse_args(argv)
    m = common.load_manifest(args.manifest)
    runs = common.select(m, kind="rate")
    args.out_dir.mkdir(parents=True, exist_ok=True)
    if not runs:
        common.not_run_figure(args, STEM, "Rate independence (docs/spec.md §2.4)",
                              "the manifest has no runs of kind 'rate'",
                              "Rate independence (docs/spec.md §2.4): not run in this profile (no runs of kind "
                              "'rate' in the manifest; config key `rate.enabled`).", m)
        common.write_json(args.out_dir, STEM, json_table(m, [], "not run"))
        return
    groups = study(runs)
    lower = any(LOWER in r.load().series for r in runs)
    verdicts = " ".join(f"{g['group']} at {g['sigma_kPa']:g} kPa: **{g['verdict']['verdict']}** "
                        f"({g['verdict']['reason']})." for g in groups)
    lower_text = ("; dashed: shear_stress_lower_box, the stress carried across the shear plane to the lower "
                  "box, without local damping's rate-dependent drag on the moving upper half (docs/shear.md, "
                  "'Damping while shearing'); its numbers are in the table for comparison, the test is on τ"
                  if lower else "; the result files have no shear_stress_lower_box column")
    caption = CAPTION.format(lower=lower_text, peak=common.peak_note(runs, m),
                             res=100 * float(common.analysis_params(runs, m).get("residual_fraction", 0.1)),
                             measures=", ".join(rate.RATE_MEASURES), nse=rate.protocol.NO_EFFECT_SE,
                             verdicts=verdicts, stem=STEM)
    fig = draw(m, groups)
    used = [r for g in groups for r in g["runs"]]
    common.finish(fig, args, STEM, caption, used, m, caption_tables(groups))
    common.write_json(args.out_dir, STEM, json_table(m, groups, "run"))


if __name__ == "__main__":
    main()
