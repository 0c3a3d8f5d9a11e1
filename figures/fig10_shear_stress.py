#!/usr/bin/python3
"""Fig. 10: shear stress against shear displacement, every group, one panel per axial stress."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from figures import common  # noqa: E402

CAPTION = ("Shear stress τ (horizontal force on the upper half over the nominal area "
           "{width_mm:g} × {width_mm:g} mm²) against shear displacement, one panel per axial stress σn, "
           "one curve per group (unbreakable and characteristic strength q0). Shaded: min–max over "
           "the repeat seeds where the profile has them.")

if __name__ == "__main__":
    common.curve_figure("fig10_shear_stress", "shear_stress_nominal", 1e-3, "shear stress $\\tau$ (kPa)", CAPTION)
