#!/usr/bin/python3
"""Fig. 7: crushed particles after shear at q0 = 5.5 MPa, 3D view coloured by generation."""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from figures import common, style  # noqa: E402

STEM = "fig07_crushed_3d"
ELEV, AZIM = 18.0, -62.0


def box_edges(res):
    """Line segments of the lower half (fixed) and the upper half (displaced), in mm."""
    w, split, h, u = common.box_outline(res)
    segs = []
    for x0, z0, z1 in ((-w / 2, 0.0, split), (-w / 2 + u, split, h)):
        xs, ys, zs = (x0, x0 + w), (-w / 2, w / 2), (z0, z1)
        for a in xs:
            for b in ys:
                segs.append(((a, a), (b, b), zs))
        for a in xs:
            for c in zs:
                segs.append(((a, a), ys, (c, c)))
        for b in ys:
            for c in zs:
                segs.append((xs, (b, b), (c, c)))
    return segs


def main(argv=None):
    args = common.parser(__doc__).parse_args(argv)
    m = common.load_manifest(args.manifest)
    runs = common.crushed_runs(m)
    fig, axes = common.panel_grid(len(runs), width=7.2, height_per_row=2.5, subplot_kw={"projection": "3d"})
    for k, (ax, run) in enumerate(zip(axes, runs)):
        res = run.load()
        p = res.final.particles
        x = p["x"] * 1e3
        g = common.generation_class(p)
        w, split, h, u = common.box_outline(res)
        ax.computed_zorder = False
        ax.set_box_aspect((w + u, w, max(h, 2 * split)), zoom=1.1)
        ax.grid(False)
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            axis.set_pane_color((1.0, 1.0, 1.0, 0.0))
        # marker area from the radius: points per mm of this axes, roughly, at this view
        bbox = ax.get_window_extent().transformed(fig.dpi_scale_trans.inverted())
        ppm = bbox.width * 72.0 * 1.1 / ((w + u) * 1.9)
        for seg in box_edges(res):
            ax.plot(*seg, color="#333333", linewidth=0.6, zorder=1)
        for cls, alpha in ((0, 0.10), (1, 0.95), (2, 1.0)):   # intact faint, crushed on top
            sel = g == cls
            if not sel.any():
                continue
            order = np.argsort(x[sel][:, 1])[::-1]   # far (large y) first
            xs = x[sel][order]
            ax.scatter(xs[:, 0], xs[:, 1], xs[:, 2], s=(2 * p["r"][sel][order] * 1e3 * ppm) ** 2,
                       c=style.generation_colour(cls), alpha=alpha, edgecolors="none", depthshade=False,
                       zorder=2 + cls)
        ax.view_init(elev=ELEV, azim=AZIM)
        ax.set_xlim(-w / 2, w / 2 + u)
        ax.set_ylim(-w / 2, w / 2)
        ax.set_zlim(0, max(h, 2 * split))
        ax.set_xlabel("x (mm)", labelpad=-4)
        ax.set_ylabel("y (mm)", labelpad=-4)
        ax.set_zlabel("z (mm)", labelpad=-6)
        ax.tick_params(pad=-2, labelsize=6)
        style.panel_title(ax, k, common.crushed_title(run), pad=0)
    fig.legend(handles=common.generation_handles(), loc="lower center", ncol=3, bbox_to_anchor=(0.5, 1.0),
               title=style.group_label(common.CRUSHED_GROUP))
    fig.subplots_adjust(left=0.0, right=0.96, bottom=0.02, top=0.94, wspace=0.08, hspace=0.15)
    caption = ("Particle crushing after the direct shear test, group q0 = 5.5 MPa, one panel per axial "
               "stress σn: every particle of the final state, marker size from its radius. Grey "
               "(drawn faint, so that the interior shows): intact original particles; green: fragments "
               "of a first crushing (generation 1); red: fragments of second or later crushing "
               "(generation ≥ 2). Lines: the fixed lower half and the upper half at its final "
               "displacement (+x) and height.")
    common.finish(fig, args, STEM, caption, runs, m)


if __name__ == "__main__":
    main()
