#!/usr/bin/python3
"""Fig. 6: the fragment pattern, a parent and its 4 children at birth and grown, drawn from the
engine's own fragment code (`crushbox fragments ... -o FILE.json`, passed as --fragments)."""
import hashlib
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from figures import common, style  # noqa: E402

STEM = "fig06_fragments"
CHILD_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728")
VIEWS = (("x", "y", 0, 1, 2), ("x", "z", 0, 2, 1), ("y", "z", 1, 2, 0))  # (h, v, ih, iv, depth)


def load_fragments(path: Path) -> dict:
    d = json.loads(Path(path).read_text(encoding="utf-8"))
    try:
        parent = {"x": np.asarray(d["parent"]["x"], float), "r": float(d["parent"]["r"])}
        kids = [{"x": np.asarray(c["x"], float), "r_birth": float(c["r_birth"]), "r_final": float(c["r_final"])}
                for c in d["children"]]
    except (KeyError, TypeError) as e:
        raise SystemExit(f"{path}: not a `crushbox fragments` file ({e})")
    if len(kids) != 4 or parent["x"].shape != (3,):
        raise SystemExit(f"{path}: expected a parent and 4 children")
    return {"parent": parent, "children": kids}


def draw_projection(ax, frag, view, radius_key):
    from matplotlib.patches import Circle
    h, v, ih, iv, depth = view
    p = frag["parent"]
    c0 = p["x"] * 1e3
    R = p["r"] * 1e3
    # farthest child first, so the nearer ones are drawn over it (orthographic, viewer on +depth)
    order = sorted(range(4), key=lambda k: frag["children"][k]["x"][depth])
    for k in order:
        ch = frag["children"][k]
        x = ch["x"] * 1e3 - c0
        ax.add_patch(Circle((x[ih], x[iv]), ch[radius_key] * 1e3, facecolor=CHILD_COLOURS[k], alpha=0.55,
                            edgecolor=CHILD_COLOURS[k], linewidth=1.0))
        ax.plot(x[ih], x[iv], "+", color="black", markersize=4, markeredgewidth=0.7)
    ax.add_patch(Circle((0, 0), R, fill=False, edgecolor="black", linestyle="--", linewidth=1.0))
    lim = R * 1.25
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.set_xlabel(f"{h} (mm)")
    ax.set_ylabel(f"{v} (mm)")


def main(argv=None):
    p = common.parser(__doc__)
    p.add_argument("--fragments", required=True, type=Path, help="output of `crushbox fragments`")
    args = p.parse_args(argv)
    m = common.load_manifest(args.manifest)
    frag = load_fragments(args.fragments)
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    fig, axes = plt.subplots(2, 3, figsize=(7.0, 4.9))
    R = frag["parent"]["r"]
    for row, (key, title) in enumerate((("r_birth", "at birth"), ("r_final", "grown"))):
        ratio = np.mean([c[key] for c in frag["children"]]) / R
        for col, view in enumerate(VIEWS):
            ax = axes[row, col]
            draw_projection(ax, frag, view, key)
            style.panel_title(ax, 3 * row + col, f"{title}, {view[0]}–{view[1]} view: child r = {ratio:.4f} R")
    handles = [Line2D([], [], color="black", linestyle="--", label=f"parent, d = {2 * R * 1e3:.2f} mm"),
               Line2D([], [], color="black", marker="+", linestyle="none", label="child centres")]
    handles += [Patch(facecolor=c, alpha=0.55, edgecolor=c, label=f"child {k + 1}") for k, c in enumerate(CHILD_COLOURS)]
    fig.legend(handles=handles, loc="lower center", ncol=6, bbox_to_anchor=(0.5, 1.0))
    fig.tight_layout()
    kids = frag["children"]
    dist = np.mean([np.linalg.norm(c["x"] - frag["parent"]["x"]) for c in kids]) / R
    rb = np.mean([c["r_birth"] for c in kids]) / R
    rf = np.mean([c["r_final"] for c in kids]) / R
    vol = 4 * rf ** 3
    caption = ("The fragment pattern (paper's Fig. 6): a parent sphere (dashed) replaced by 4 equal "
               "children in a regular tetrahedron, drawn in three orthographic projections "
               "(each sphere projects to a circle of its own radius), at birth (top: mutually tangent, "
               "inscribed) and after the linear expansion that restores the parent's volume (bottom: the "
               "siblings overlap; the engine ramps this growth over many steps).")
    digest = hashlib.sha256(args.fragments.read_bytes()).hexdigest()[:16]
    extra = (f"Drawn from the engine's fragment code: `crushbox fragments` output `{args.fragments.name}` "
             f"(sha256 {digest}…). Measured: child centres at {dist:.5f} R from the parent centre "
             f"(theory (3 − √6) R = 0.55051 R), child radius at birth {rb:.5f} R (theory (√6 − 2) R = "
             f"0.44949 R), grown {rf:.5f} R (theory 4^(−1/3) R = 0.62996 R); grown children's total "
             f"volume {vol:.4f} × the parent's.")
    common.finish(fig, args, STEM, caption, [], m, extra)


if __name__ == "__main__":
    main()
