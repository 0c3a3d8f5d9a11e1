#!/usr/bin/python3
"""The plot of one protocol comparison (docs/protocol.md): the seed-ensemble mean curves of
two protocol tables, A and B (analysis.protocol `table --curves`), or of a series of tables
(e.g. growth durations, in the order given), one row per group and axial stress found in all,
τ/σ, height change and crushed fraction of the originals against the shear displacement,
each mean with a band of ±2 standard errors (the ensemble test's margin).

    /usr/bin/python3 figures/protocol_plot.py A_curves.csv B_curves.csv [...] --names A B [...] -o OUT.png

Writes OUT.png and OUT.pdf (figures.style.save_figure). Bad input: one line naming the file,
exit status 2.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from analysis import protocol  # noqa: E402
from figures import style  # noqa: E402

import matplotlib.pyplot as plt  # noqa: E402

COLUMNS = (("stress_ratio", "τ/σ [-]"), ("height_change_mm", "Δh [mm]"),
           ("crushed_fraction", "originals crushed [%]"))
CASCADE_COLUMN = ("particles_per_original", "particles / originals [-]")
SCALE = {"crushed_fraction": 100.0}
COLOURS = ("#000000", "#d62728")


def colours(n: int) -> list:
    """Black and red for a comparison; for a series, an ordered colour map."""
    return list(COLOURS) if n == 2 else [plt.cm.viridis(k / (n - 1)) for k in range(n)]


def fragments_crush(table: dict) -> bool:
    """Whether fragments crush in some cell of a curve table (a cascade, d_lim below the
    children's size): the particle count per original then exceeds 1 + 3 x the crushed
    fraction by more than the tables' 6-digit rounding (1e-4, below one crush in 10,000
    originals)."""
    for (group, sigma, measure), c in table.items():
        if measure == CASCADE_COLUMN[0]:
            crushed = table.get((group, sigma, "crushed_fraction"))
            if crushed is not None and (c["mean"] - 1.0 - 3.0 * crushed["mean"]).max() > 1e-4:
                return True
    return False


def plot(tables: list[dict], names: list[str], out: Path) -> list[Path]:
    cells = sorted(set.intersection(*({k[:2] for k in t} for t in tables)),
                   key=lambda c: (c[0] == protocol.GROUP_UNBREAKABLE, c))
    if not cells:
        raise ValueError("the curve tables share no group and axial stress")
    columns = COLUMNS + ((CASCADE_COLUMN,) if any(fragments_crush(t) for t in tables) else ())
    fig, axes = plt.subplots(len(cells), len(columns), figsize=(3.7 * len(columns), 3.0 * len(cells)),
                             squeeze=False)
    for row, (group, sigma) in enumerate(cells):
        for col, (measure, label) in enumerate(columns):
            ax = axes[row][col]
            ax.set_xlabel("shear displacement [mm]")
            ax.set_ylabel(label)
            drawn = False
            for table, name, colour in zip(tables, names, colours(len(tables))):
                c = table.get((group, sigma, measure))
                if c is None:
                    continue
                k = SCALE.get(measure, 1.0)
                ax.plot(c["u"], k * c["mean"], color=colour, lw=1.2, label=f"{name} (n = {c['n']})")
                ax.fill_between(c["u"], k * (c["mean"] - 2 * c["se"]), k * (c["mean"] + 2 * c["se"]),
                                color=colour, alpha=0.2, lw=0)
                drawn = True
            if not drawn:
                ax.set_axis_off()
                continue
            ax.set_title(f"{style.group_label(group)}, {style.sigma_label(sigma)}", fontsize="small")
            if row == 0 and col == 0:
                ax.legend(fontsize="small")
    what = f"{names[1]} against {names[0]}" if len(tables) == 2 else "series " + ", ".join(names)
    style.note(fig, f"{what}: seed-ensemble means, bands ±2 standard errors")
    fig.tight_layout()
    return style.save_figure(fig, out.parent, out.stem)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("tables", nargs="+", help="curve tables (TABLE_curves.csv), at least two")
    ap.add_argument("--names", nargs="+", help="one name per table (default A, B, ...)")
    ap.add_argument("-o", "--output", required=True, type=Path, help="OUT.png (and OUT.pdf)")
    args = ap.parse_args(argv)
    names = args.names or [chr(ord("A") + k) for k in range(len(args.tables))]
    if len(args.tables) < 2 or len(names) != len(args.tables):
        print(f"protocol_plot: {len(args.tables)} tables and {len(names)} names: give at least two "
              "tables and one name each", file=sys.stderr)
        return 2
    tables = []
    for path in args.tables:
        try:
            tables.append(protocol.read_curves(path))
        except (OSError, ValueError, KeyError) as e:
            print(f"protocol_plot: {path}: {e}", file=sys.stderr)
            return 2
    try:
        plot(tables, names, args.output)
    except ValueError as e:
        print(f"protocol_plot: {', '.join(args.tables)}: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
