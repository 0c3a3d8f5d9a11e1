#!/usr/bin/python3
"""Fig. 12: specimen height change against shear displacement, one panel per axial stress."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from figures.fig10_shear_stress import curve_figure  # noqa: E402

CAPTION = ("Specimen height change Δh = h − h₀ (top platen, h₀ at the start of shear) against "
           "shear displacement, one panel per axial stress σn, one curve per group. Negative Δh is "
           "contraction, positive dilation. Shaded: min–max over the repeat seeds where the "
           "profile has them.")

if __name__ == "__main__":
    curve_figure("fig12_height_change", "height_change", 1e3, "height change Δh (mm)", CAPTION,
                 zero_line=True, sharey=True)
