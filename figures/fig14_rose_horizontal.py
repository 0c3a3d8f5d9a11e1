#!/usr/bin/python3
"""Fig. 14: contact force roses in the horizontal (xy) projection at 0/10/20 % shear displacement."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from figures.fig13_rose_vertical import rose_figure  # noqa: E402

if __name__ == "__main__":
    rose_figure("xy", "fig14_rose_horizontal", "horizontal")
