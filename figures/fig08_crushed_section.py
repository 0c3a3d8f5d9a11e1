#!/usr/bin/python3
"""Fig. 8: crushed particles after shear at q0 = 5.5 MPa, mid-plane section y = 0 (exact circles)."""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from figures import common, style  # noqa: E402

STEM = "fig08_crushed_section"


def section(particles: dict, y0: float = 0.0):
    """Circles cut by the plane y = y0: (centres x, z [mm], radii [mm], generation class)."""
    x, r = particles["x"], particles["r"]
    dy = x[:, 1] - y0
    cut = np.abs(dy) < r
    rc = np.sqrt(r[cut] ** 2 - dy[cut] ** 2)
    return x[cut][:, 0] * 1e3, x[cut][:, 2] * 1e3, rc * 1e3, common.generation_class(particles)[cut]


def draw_box(ax, res):
    w, split, h, u = common.box_outline(res)
    kw = dict(color="black", linewidth=1.0)
    ax.plot([-w / 2, -w / 2, w / 2, w / 2], [split, 0, 0, split], **kw)                # lower half
    ax.plot([-w / 2 + u, -w / 2 + u, w / 2 + u, w / 2 + u], [split, h, h, split], **kw)  # upper half
    ax.plot([-w / 2, w / 2 + u], [split, split], color="#555555", linewidth=0.6, linestyle=":")


def main(argv=None):
    args = common.parser(__doc__).parse_args(argv)
    m = common.load_manifest(args.manifest)
    runs = common.crushed_runs(m)
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle
    fig, axes = common.panel_grid(len(runs), width=7.2, height_per_row=2.2, sharex=True, sharey=True)
    for k, (ax, run) in enumerate(zip(axes, runs)):
        res = run.load()
        xs, zs, rs, g = section(res.final.particles)
        for cls in (0, 1, 2):   # intact first, crushed on top
            sel = g == cls
            pc = PatchCollection([Circle((a, b), c) for a, b, c in zip(xs[sel], zs[sel], rs[sel])],
                                 facecolor=style.generation_colour(cls), edgecolor="#404040", linewidth=0.25)
            ax.add_collection(pc)
        draw_box(ax, res)
        w, split, h, u = common.box_outline(res)
        ax.set_xlim(-w / 2 - 3, w / 2 + u + 3)
        ax.set_ylim(-3, max(h, res.box_height * 1e3) + 3)
        ax.set_aspect("equal")
        ax.grid(False)
        style.panel_title(ax, k, common.crushed_title(run))
        ax.set_xlabel("x, shear direction (mm)")
        ax.set_ylabel("z (mm)")
        ax.tick_params(labelbottom=True, labelleft=True)
    fig.legend(handles=common.generation_handles(), loc="lower center", ncol=3, bbox_to_anchor=(0.5, 1.0),
               title=style.group_label(common.CRUSHED_GROUP))
    fig.tight_layout()
    caption = ("Particle crushing after the direct shear test, group q0 = 5.5 MPa, one panel per axial "
               "stress σn: section of the final state by the vertical mid-plane y = 0. Each sphere the "
               "plane cuts is drawn as the exact circle of the cut, radius √(r² − y²). Grey: intact "
               "original particles; green: fragments of a first crushing (generation 1); red: fragments "
               "of second or later crushing (generation ≥ 2). Black: the fixed lower half and the upper "
               "half at its final displacement and height; dotted: the shear plane.")
    common.finish(fig, args, STEM, caption, runs, m)


if __name__ == "__main__":
    main()
