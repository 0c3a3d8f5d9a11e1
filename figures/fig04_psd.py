#!/usr/bin/python3
"""Fig. 4: particle size distribution of the validation specimen, target vs generated."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from figures import common, style  # noqa: E402

STEM = "fig04_psd"


def main(argv=None):
    args, m, runs = common.setup(__doc__, "validation", argv)
    runs = [r for r in runs if r.load().gradation]
    common.require(runs, "validation (with a gradation)", m)
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(4.2, 3.2))
    g0 = runs[0].load().gradation
    ax.plot(g0["size"] * 1e3, g0["target_passing"] * 100, color="black", linewidth=2.0, marker="o",
            markersize=5, markerfacecolor="white", label="target (sieve table, docs/spec.md §1)", zorder=3)
    for r in runs:
        g = r.load().gradation
        n = int(r.load().consolidation.get("particles", 0))
        ax.plot(g["size"] * 1e3, g["generated_passing"] * 100, color=style.sigma_colour(r.sigma_kPa),
                linestyle=style.SIGMA_LINESTYLES.get(int(r.sigma_kPa), "-"), marker="x", markersize=4,
                label=f"generated, specimen for {style.sigma_label(r.sigma_kPa)} ({n:,} particles)", zorder=4)
    ax.set_xscale("log")
    ax.set_xlim(8, 50)
    ax.set_xticks([10, 12.5, 16, 20, 25, 31.5, 40, 45])
    ax.set_xticklabels(["10", "12.5", "16", "20", "25", "31.5", "40", "45"])
    ax.minorticks_off()
    ax.set_ylim(0, 102)
    ax.set_xlabel("particle size (mm, log scale)")
    ax.set_ylabel("passing by mass (%)")
    ax.legend(loc="lower right")
    style.note(fig, "The laboratory gradation curve (paper's Fig. 4) is not published as numbers; "
               "the target is the decided table of docs/spec.md §1.")
    fig.subplots_adjust(bottom=0.2)
    caption = ("Particle size distribution of the validation specimen (large direct shear box "
               "500 × 500 × 300 mm): percentage passing by mass against particle size on a log axis. "
               "Black: the target sieve table (docs/spec.md §1, a decided stand-in, since the paper's laboratory "
               "curve is not published as numbers); coloured: the gradation the engine generated for each "
               "validation specimen (sizes inside each sieve interval from a truncated Gaussian).")
    common.finish(fig, args, STEM, caption, runs, m)


if __name__ == "__main__":
    main()
