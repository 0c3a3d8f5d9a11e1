#!/usr/bin/python3
"""Fig. 13: contact force roses in the vertical (xz) projection at 0/10/20 % shear displacement.

The body of the rose figures: Fig. 14 (fig14_rose_horizontal.py) draws the horizontal (xy)
projection with `rose_figure` from here.
"""
import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from figures import common, style  # noqa: E402

ROSE_GROUPS = ("unbreakable", "q3.00", "q5.50")  # strongest contrast: no crushing, weakest, strongest
PLANE_AXES = {"xz": ("x", "z"), "xy": ("x", "y")}


def rose_parser(description: str) -> argparse.ArgumentParser:
    p = common.parser(description)
    p.add_argument("--sigma", type=float, default=None,
                   help="axial stress [kPa] to draw (default: the largest of the profile's main runs)")
    p.add_argument("--groups", default=",".join(ROSE_GROUPS),
                   help="comma-separated groups to overlay (those absent are skipped; none present: all)")
    return p


def _step_outline(centres: np.ndarray, values: np.ndarray, sector: float):
    """The rose as a closed stepped outline: each sector an arc at its value (NaN as 0)."""
    v = np.nan_to_num(values, nan=0.0)
    th, r = [], []
    for c, val in zip(centres, v):
        arc = np.linspace(c - sector / 2, c + sector / 2, 6)
        th.extend(arc)
        r.extend([val] * len(arc))
    return np.array(th + th[:1]), np.array(r + r[:1])


def rose_figure(plane: str, stem: str, what: str, argv=None) -> None:
    """Figs. 13 (plane 'xz') and 14 ('xy'): normal and tangential contact force roses at the
    snapshots (0/10/20 % of the box width), the selected groups overlaid, one axial stress."""
    from analysis import fabric
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator
    args = rose_parser(f"{stem}: contact force roses, {what} projection").parse_args(argv)
    m = common.load_manifest(args.manifest)
    main_runs = common.require(common.select(m, kind="main"), "main", m)
    sigma = args.sigma if args.sigma is not None else max(common.sigmas(main_runs))
    at_sigma = common.require(common.select(m, kind="main", sigma=sigma), f"main σn = {sigma:g} kPa", m)
    wanted = [g.strip() for g in args.groups.split(",") if g.strip()]
    runs = [r for r in at_sigma if r.group in wanted] or at_sigma
    n_snap = max(len(r.load().snapshots) for r in runs)
    sector = np.radians(10.0)
    h_name, v_name = PLANE_AXES[plane]
    forces = (("fn", "normal", "mean normal force $|f_n|$ (N)"),
              ("ft", "tangential", "mean tangential force $|f_t|$ (N)"))
    fig, axes = plt.subplots(2, n_snap, figsize=(2.45 * n_snap, 6.0), subplot_kw={"projection": "polar"},
                             squeeze=False)
    table = ["| run | snapshot | u (mm) | force | contacts | f0 (N) | a | θa (°) |", "|---|---|---|---|---|---|---|---|"]
    roses = {}
    for run in runs:
        res = run.load()
        for j, snap in enumerate(res.snapshots):
            c = fabric.contact_forces(snap)
            for key, name, _ in forces:
                if len(c[key]) < 3:
                    continue
                cen, val = fabric.rose(c["normal"], c[key], plane, sector_deg=10.0)
                f0, a, th = fabric.fourier_anisotropy(cen, val)
                roses[(run.name, j, key)] = (cen, val, a, th)
                table.append(f"| {run.name} | {j} | {snap.shear_displacement * 1e3:.1f} | {name} | {len(c[key])} | "
                             f"{f0:.3g} | {a:.3f} | {np.degrees(th):.1f} |")
    for i, (key, name, rlabel) in enumerate(forces):
        rmax = max([np.nanmax(v[1]) for k, v in roses.items() if k[2] == key] + [1e-12]) * 1.08
        for j in range(n_snap):
            ax = axes[i, j]
            notes = []
            u_mm = None
            for run in runs:
                if (run.name, j, key) not in roses:
                    continue
                cen, val, a, th = roses[(run.name, j, key)]
                snap = run.load().snapshots[j]
                u_mm, frac = snap.shear_displacement * 1e3, 100 * snap.shear_displacement / run.load().box_width
                t, r = _step_outline(cen, val, sector)
                colour = style.group_colour(run.group)
                ax.plot(t, r, color=colour, linewidth=1.0, label=style.group_label(run.group))
                notes.append((colour, f"a = {a:.2f}, θa = {int(round(np.degrees(th))) % 180}°"))
            ax.set_ylim(0, rmax)
            ax.set_thetagrids(np.arange(0, 360, 45),
                              [f"0° (+{h_name})", "45°", f"90° (+{v_name})", "135°", "180°", "225°", "270°", "315°"],
                              fontsize=6)
            ax.tick_params(axis="y", labelsize=5.5)
            ax.yaxis.set_major_locator(MaxNLocator(3))
            ax.set_rlabel_position(67.5)
            if u_mm is not None:
                style.panel_title(ax, i * n_snap + j, f"{name}, u = {u_mm:.1f} mm ({frac:.0f} %)", pad=12)
            for n, (colour, text) in enumerate(notes):
                ax.text(0.5, -0.17 - 0.075 * n, text, transform=ax.transAxes, ha="center", va="top",
                        color=colour, fontsize=6)
        axes[i, 0].text(-0.32, 0.5, rlabel, transform=axes[i, 0].transAxes, rotation=90, ha="center",
                        va="center")
    common.figure_legend(fig, list(axes.ravel()), title=style.sigma_label(sigma))
    fig.tight_layout(h_pad=3.0 + 0.6 * len(runs))
    ref = max(runs, key=lambda r: len(r.load().snapshots)).load()
    snap_text = (", ".join(f"{sn.shear_displacement * 1e3:.1f}" for sn in ref.snapshots) + " mm, i.e. "
                 + ", ".join(f"{100 * sn.shear_displacement / ref.box_width:.0f}" for sn in ref.snapshots)
                 + " % of the box width")
    caption = (f"Contact force roses in the {what} ({h_name}–{v_name}) projection, {style.sigma_label(sigma)}"
               f"".replace("$\\sigma_n$", "σn") +
               f": mean contact force per 10° sector of the contact-normal direction projected on the "
               f"{h_name}–{v_name} plane (centrosymmetric: each contact counts at θ and θ + 180°), normal "
               f"force (top) and tangential force (bottom), at the snapshots u = {snap_text} (the paper's: 0, 10 "
               f"and 20 %); groups overlaid in their colours (particle–particle contacts only; analysis.fabric). "
               f"θ is measured from +{h_name} towards +{v_name}. Under each rose: the second-order Fourier "
               f"anisotropy f(θ) = f0·[1 + a·cos 2(θ − θa)] of each group.")
    common.finish(fig, args, stem, caption, runs, m, "Fourier fits:\n\n" + "\n".join(table))


if __name__ == "__main__":
    rose_figure("xz", "fig13_rose_vertical", "vertical")
