#!/usr/bin/python3
"""Fig. 11: strength envelopes, peak shear stress against axial stress per group, linear fits."""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from figures import common, style  # noqa: E402

STEM = "fig11_envelopes"


def main(argv=None):
    args, m, runs = common.setup(__doc__, "main", argv)
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5.0, 3.8))
    smax = max(common.sigmas(runs))
    xs = np.linspace(0.0, smax * 1.08, 50)
    table = ["| group | σn (kPa) | peak τ (kPa) | at displacement (mm) |", "|---|---|---|---|"]
    fits = ["| group | friction angle φ (°) | cohesion c (kPa) | R² | rel. RMS residual | curvature |",
            "|---|---|---|---|---|---|"]
    tmax = 0.0
    for g in common.groups(runs):
        grs = [r for r in runs if r.group == g]
        pts = [(r.sigma_kPa, *common.peak(r)) for r in grs]
        s = np.array([p[0] for p in pts])
        t = np.array([p[2] for p in pts]) * 1e-3
        tmax = max(tmax, t.max())
        for r, p in zip(grs, pts):
            table.append(f"| {g} | {p[0]:g} | {p[2] * 1e-3:.2f} | {p[1] * 1e3:.2f} |")
        c = style.group_colour(g)
        fit = common.envelope(s * 1e3, t * 1e3)
        label = style.group_label(g)
        if fit is not None:
            tanp = np.tan(np.radians(fit["friction_angle_deg"]))
            ax.plot(xs, fit["cohesion_Pa"] * 1e-3 + tanp * xs, color=c, linewidth=0.9, zorder=2)
            label += f": φ = {fit['friction_angle_deg']:.1f}°, c = {style.num(fit['cohesion_Pa'] * 1e-3)} kPa"
            fits.append(f"| {g} | {fit['friction_angle_deg']:.2f} | {fit['cohesion_Pa'] * 1e-3:.2f} | "
                        f"{fit['r2']:.4f} | {fit['rel_rms_residual']:.4f} | {fit['quad_curvature']:.4f} |")
        # joined points show how far the envelope bends from its straight fit
        ax.plot(s, t, color=c, marker=style.GROUP_MARKERS.get(g, "o"), linestyle=":", linewidth=0.7,
                markersize=5, markerfacecolor="white", markeredgewidth=1.1, label=label, zorder=3)
    ax.set_xlim(0, smax * 1.08)
    ax.set_ylim(0, tmax * 1.12)
    ax.set_xlabel("axial stress $\\sigma_n$ (kPa)")
    ax.set_ylabel("peak shear stress $\\tau_p$ (kPa)")
    ax.legend(loc="upper left", fontsize=6.5)
    caption = ("Strength envelopes: peak shear stress against axial stress σn for each group "
               "(unbreakable and characteristic strength q0), markers joined by dotted lines, with the "
               "least-squares Mohr–Coulomb line τ = c + σn·tan φ of each group (solid; φ and c in the "
               "legend).")
    extra = (common.peak_note(runs, m) + " Curvature: the quadratic coefficient times the squared stress range "
             "over the mean τ (analysis.metrics.envelope_fit; negative = flattening at high stress).\n\n"
             + "\n".join(fits) + "\n\nPeaks:\n\n" + "\n".join(table))
    common.finish(fig, args, STEM, caption, runs, m, extra)


if __name__ == "__main__":
    main()
