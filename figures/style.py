"""One style for every crushbox figure: headless, fixed colours per group, byte-stable output.

Every figure script imports this module first (it selects the Agg backend) and saves through
`save_figure`, which writes DIR/STEM.png and DIR/STEM.pdf atomically (a temporary name in the
same directory, then a rename) with the metadata that would change from run to run removed.
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

from analysis.atomic import write_atomic  # the one atomic writer of the Python code

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

STYLE_FILE = Path(__file__).with_name("crushbox.mplstyle")
plt.style.use(str(STYLE_FILE))

DPI = 200

# Group order and colours, the same in every figure (unbreakable black, then weak -> strong).
GROUPS = ("unbreakable", "q3.00", "q3.75", "q4.50", "q5.00", "q5.50")
GROUP_COLOURS = {
    "unbreakable": "#000000",
    "q3.00": "#d62728",
    "q3.75": "#ff7f0e",
    "q4.50": "#2ca02c",
    "q5.00": "#1f77b4",
    "q5.50": "#9467bd",
}
GROUP_MARKERS = {"unbreakable": "o", "q3.00": "v", "q3.75": "^", "q4.50": "s", "q5.00": "D", "q5.50": "P"}

# Axial stresses (kPa) get their own palette (validation 100/200/300 and main 150..300).
SIGMA_COLOURS = {
    100: "#66c2a5", 150: "#1b9e77", 200: "#d95f02", 250: "#7570b3", 300: "#e7298a",
}
SIGMA_LINESTYLES = {100: ":", 150: "-", 200: "--", 250: "-.", 300: (0, (5, 1, 1, 1, 1, 1))}

# Crushing generation of a particle (Figs. 7-8, paper's colours).
GENERATION_COLOURS = {0: "#b0b0b0", 1: "#2ca02c", 2: "#d62728"}  # 2 stands for >= 2
GENERATION_LABELS = {0: "intact", 1: "crushed once (generation 1)", 2: "crushed twice or more (generation ≥ 2)"}

# Size classes by generation: 5.0 -> 3.15 -> 1.98 -> 1.25 -> 0.79 mm (docs/spec.md §2.3).
SIZE_CLASSES_MM = (5.0, 3.15, 1.98, 1.25, 0.79)


def num(value: float, fmt: str = "{:.1f}") -> str:
    """A number for labels, with a true minus sign (as the tick labels have)."""
    return fmt.format(value).replace("-", "\u2212")


def group_colour(group: str) -> str:
    return GROUP_COLOURS.get(group, "#7f7f7f")


def group_label(group: str) -> str:
    """'unbreakable' or 'q0 = 3.00 MPa' (the legend names q0)."""
    if group == "unbreakable":
        return "unbreakable"
    if group.startswith("q"):
        return f"$q_0$ = {float(group[1:]):.2f} MPa"
    return group


def sigma_label(sigma_kpa: float) -> str:
    return f"$\\sigma_n$ = {sigma_kpa:g} kPa"


def sigma_colour(sigma_kpa: float) -> str:
    return SIGMA_COLOURS.get(int(round(sigma_kpa)), "#7f7f7f")


def generation_colour(generation: int) -> str:
    return GENERATION_COLOURS[min(int(generation), 2)]


def panel_title(ax, index: int, text: str = "", **kw) -> None:
    """'(a) text', '(b) text', ...: the panel letter leads the title, as in the paper's
    multi-panel figures (never over the data)."""
    ax.set_title(f"({chr(ord('a') + index)}) {text}".rstrip(), **kw)


def note(fig, text: str) -> None:
    """A small grey note under the figure (e.g. 'laboratory curve not published')."""
    fig.text(0.5, 0.005, text, ha="center", va="bottom", fontsize=7, color="#555555", style="italic")


PNG_METADATA = {"Software": None}
PDF_METADATA = {"Creator": "crushbox figures", "Producer": "crushbox figures (matplotlib)",
                "CreationDate": None, "ModDate": None}


def save_figure(fig, out_dir: Path, stem: str) -> list[Path]:
    """Writes OUT_DIR/STEM.png (DPI) and .pdf atomically and byte-stably; closes the figure."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    png, pdf = out_dir / f"{stem}.png", out_dir / f"{stem}.pdf"
    write_atomic(png, lambda p: fig.savefig(p, format="png", dpi=DPI, metadata=PNG_METADATA))
    write_atomic(pdf, lambda p: fig.savefig(p, format="pdf", metadata=PDF_METADATA))
    plt.close(fig)
    return [png, pdf]
