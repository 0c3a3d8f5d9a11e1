#!/usr/bin/python3
"""Fig. 9: number of particles by size class after each test, grouped by q0, per axial stress."""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from analysis import metrics  # noqa: E402
from figures import common, style  # noqa: E402

STEM = "fig09_size_classes"


def main(argv=None):
    args, m, runs = common.setup(__doc__, "main", argv)
    ss, gs = common.sigmas(runs), common.groups(runs)
    classes = metrics.GENERATION_DIAMETERS
    fig, axes = common.panel_grid(len(ss), height_per_row=2.5, sharey=True)
    width = 0.8 / len(gs)
    table = ["| run | " + " | ".join(f"{d * 1e3:g} mm" for d in classes) + " |",
             "|---|" + "---|" * len(classes)]
    ymax = 1
    for k, (ax, s) in enumerate(zip(axes, ss)):
        for j, g in enumerate(gs):
            run = next((r for r in runs if r.group == g and r.sigma_kPa == s), None)
            if run is None:
                continue
            counts = metrics.size_class_counts(2 * run.load().final.particles["r"], classes)
            ymax = max(ymax, max(counts))
            table.append(f"| {run.name} | " + " | ".join(str(c) for c in counts) + " |")
            xs = np.arange(len(classes)) + (j - (len(gs) - 1) / 2) * width
            ax.bar(xs, np.where(np.array(counts) > 0, counts, np.nan), width=width * 0.95,
                   color=style.group_colour(g), label=style.group_label(g), linewidth=0)
        ax.set_xticks(np.arange(len(classes)))
        ax.set_xticklabels([str(round(d * 1e3, 2)) for d in classes])
        ax.set_xlabel("size class: particle diameter (mm)")
        ax.set_ylabel("number of particles")
        ax.set_yscale("log")
        ax.grid(axis="x", visible=False)
        ax.tick_params(labelleft=True)
        style.panel_title(ax, k, style.sigma_label(s))
    axes[0].set_ylim(0.7, ymax * 3)
    common.figure_legend(fig, axes)
    fig.tight_layout()
    caption = ("Number of particles in each size class after the direct shear test, one panel per axial "
               "stress σn, one bar per group (unbreakable and characteristic strength q0); log scale, "
               "empty classes have no bar. The classes are the fragment generations 5.0 → 3.15 → 1.98 → "
               "1.25 → 0.79 mm (a fragment still growing after its birth counts in its own class; edges: "
               "analysis.metrics.size_class_edges).")
    common.finish(fig, args, STEM, caption, runs, m, "Counts:\n\n" + "\n".join(table))


if __name__ == "__main__":
    main()
