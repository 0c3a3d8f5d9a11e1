#!/usr/bin/python3
"""Fig. 5: validation runs, shear stress against shear displacement at 100/200/300 kPa."""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from figures import common, style  # noqa: E402

STEM = "fig05_validation"


def main(argv=None):
    args, m, runs = common.setup(__doc__, "validation", argv)
    import matplotlib.pyplot as plt
    fig, (ax, axe) = plt.subplots(1, 2, figsize=(7.0, 3.0), gridspec_kw={"width_ratios": [1.6, 1]})
    peaks = []
    for r in runs:
        res = r.load()
        u, tau = common.curve(res, "shear_stress_nominal", 1e-3)
        pk = common.peak(r)
        peaks.append((r.sigma_kPa, pk[1] * 1e-3))
        c = style.sigma_colour(r.sigma_kPa)
        ax.plot(u, tau, color=c, label=style.sigma_label(r.sigma_kPa))
        ax.plot(pk[0] * 1e3, pk[1] * 1e-3, marker="o", color=c, markerfacecolor="white", zorder=5)
    ax.set_xlabel("shear displacement (mm)")
    ax.set_ylabel("shear stress $\\tau$ (kPa)")
    ax.set_xlim(left=0)
    ax.set_ylim(0, 1.3 * max(t for _, t in peaks))
    ax.legend(loc="upper center", ncol=3, handlelength=1.5, columnspacing=1.0)
    style.panel_title(ax, 0, "shear stress–displacement curves")
    s, t = np.array(peaks).T
    fit = common.envelope(s * 1e3, t * 1e3)
    axe.plot(s, t, "o", color="black", markerfacecolor="white", label="peak τ")
    xs = np.linspace(0, max(s) * 1.1, 50)
    if fit is not None:
        axe.plot(xs, (fit["cohesion_Pa"] + np.tan(np.radians(fit["friction_angle_deg"])) * xs * 1e3) * 1e-3, color="black",
                 label=f"φ = {fit['friction_angle_deg']:.1f}°, c = {style.num(fit['cohesion_Pa'] * 1e-3)} kPa")
    axe.set_xlim(0, max(s) * 1.1)
    axe.set_ylim(0, max(t) * 1.2)
    axe.set_xlabel("axial stress $\\sigma_n$ (kPa)")
    axe.set_ylabel("peak shear stress $\\tau_p$ (kPa)")
    axe.legend(loc="lower right")
    style.panel_title(axe, 1, "linear envelope of the peaks")
    style.note(fig, "Laboratory curves (paper's Fig. 5) not available as numbers: only the numerical curves are shown.")
    fig.subplots_adjust(bottom=0.22, wspace=0.3)
    extra = common.peak_note(runs, m) + ("" if fit is None else " " + (
        f"Envelope of the peaks: friction angle φ = {fit['friction_angle_deg']:.2f}°, cohesion c = "
        f"{fit['cohesion_Pa'] * 1e-3:.2f} kPa (least squares over {len(s)} axial stresses, R² = {fit['r2']:.3f})."))
    caption = ("Validation against the paper's large direct shear test (box 500 × 500 × 300 mm, "
               "graded granite up to 45 mm, unbreakable particles): (a) shear stress against shear "
               "displacement at the validation axial stresses (open circles: the peaks), (b) peak shear stress against axial "
               "stress with a linear (Mohr–Coulomb) envelope. The paper's laboratory curves are not "
               "given as numbers and cannot be overlaid.")
    common.finish(fig, args, STEM, caption, runs, m, extra)


if __name__ == "__main__":
    main()
