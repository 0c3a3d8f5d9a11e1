#!/usr/bin/python3
"""Fig. 10: shear stress against shear displacement, every group, one panel per axial stress.

The body of the curve figures: Fig. 12 (fig12_height_change.py) draws its column with
`curve_figure` from here.
"""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from figures import common, style  # noqa: E402

CAPTION = ("Shear stress τ (horizontal force on the upper half over the nominal area "
           "{width_mm:g} × {width_mm:g} mm²) against shear displacement, one panel per axial stress σn, "
           "one curve per group (unbreakable and characteristic strength q0). Shaded: min–max over "
           "the repeat seeds where the profile has them.")


def seed_band(manifest: common.Manifest, run: common.Run, column: str, scale: float):
    """(u [mm], lo, hi) across the main run and the manifest's kind 'seed' runs of its group
    and axial stress, on the main run's displacement grid; None when there are no seed runs."""
    extra = common.select(manifest, kind="seed", group=run.group, sigma=run.sigma_kPa)
    if not extra:
        return None
    u, y = common.curve(run.load(), column, scale)
    ys = [y]
    for r in extra:
        ue, ye = common.curve(r.load(), column, scale)
        ys.append(np.interp(u, ue, ye, left=np.nan, right=np.nan))
    ys = np.vstack(ys)
    return u, np.nanmin(ys, axis=0), np.nanmax(ys, axis=0), [run] + extra


def curves_per_sigma(manifest: common.Manifest, runs: list[common.Run], column: str, scale: float, ylabel: str,
                     used: list[common.Run], zero_line: bool = False, sharey: bool = False):
    """Figs. 10 and 12 (fig12_height_change draws with this too): one panel per axial stress, one curve per group (group colours),
    min-max band over the kind 'seed' runs where the manifest has them."""
    ss = common.sigmas(runs)
    fig, axes = common.panel_grid(len(ss), sharex=True, sharey=sharey)
    for k, (ax, s) in enumerate(zip(axes, ss)):
        for run in [r for r in runs if r.sigma_kPa == s]:
            c = style.group_colour(run.group)
            u, y = common.curve(run.load(), column, scale)
            ax.plot(u, y, color=c, label=style.group_label(run.group))
            used.append(run)
            band = seed_band(manifest, run, column, scale)
            if band is not None:
                ub, lo, hi, band_runs = band
                ax.fill_between(ub, lo, hi, color=c, alpha=0.18, linewidth=0,
                                label="shaded: min–max over repeat seeds")
                used.extend(band_runs[1:])
        if zero_line:
            ax.axhline(0.0, color="#888888", linewidth=0.6, zorder=0)
        ax.set_xlabel("shear displacement (mm)")
        ax.set_ylabel(ylabel)
        ax.set_xlim(left=0)
        ax.tick_params(labelbottom=True, labelleft=True)
        style.panel_title(ax, k, style.sigma_label(s))
    fig.tight_layout()
    common.figure_legend(fig, axes)
    return fig, axes


def curve_figure(stem: str, column: str, scale: float, ylabel: str, caption: str, argv=None, **kw) -> None:
    """The whole of Fig. 10 (and of Fig. 12, with its column): a series column against displacement for the main runs."""
    args, m, runs = common.setup(f"{stem}: {ylabel} against shear displacement", "main", argv)
    used: list[common.Run] = []
    fig, _ = curves_per_sigma(m, runs, column, scale, ylabel, used, **kw)
    common.finish(fig, args, stem, caption.format(width_mm=runs[0].load().box_width * 1e3), used, m)


if __name__ == "__main__":
    curve_figure("fig10_shear_stress", "shear_stress_nominal", 1e-3, "shear stress $\\tau$ (kPa)", CAPTION)
