#!/usr/bin/python3
"""docs/specimen_uniformity.png: two full-scale unbreakable runs from specimens compacted with
and without friction: porosity by layer at the start of shear, tau/sigma and height change.

    /usr/bin/python3 docs/plot_specimen_uniformity.py GRADED.h5 UNIFORM.h5 -o docs/specimen_uniformity.png

Run from the repository root (it imports the analysis package). Layers as the summaries'
(config/claims.yaml `analysis`: porosity_layer_diameters, porosity_margin_diameters).
"""
import argparse
import os
import sys

sys.path.insert(0, os.getcwd())
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from analysis import metrics
from analysis.config import load_config
from analysis.reader import load_result

ap = argparse.ArgumentParser()
ap.add_argument("graded")
ap.add_argument("uniform")
ap.add_argument("-o", required=True)
a = ap.parse_args()
layers = load_config()["analysis"]  # the summaries' layer thickness and margin
fig, ax = plt.subplots(1, 3, figsize=(12, 4), gridspec_kw={"width_ratios": [1, 1.6, 1.6]})
for path, label, c in [(a.graded, "frictionless compaction (until 2026-12-13)", "C1"),
                       (a.uniform, "compaction friction 0.25 (default)", "C0")]:
    r = load_result(path)
    p0 = r.snapshots[0].particles
    x, rad = np.asarray(p0["x"]), np.asarray(p0["r"])
    d = 2 * rad.max()
    prof = metrics.porosity_profile(x, rad, r.box_width, layers["porosity_layer_diameters"] * d,
                                    layers["porosity_margin_diameters"] * d)
    ax[0].plot(prof["porosity"], np.array(prof["mid_height_m"]) * 1e3, "o-", color=c, label=label)
    s = r.series
    u = np.asarray(s["shear_displacement"]) * 1e3
    ax[1].plot(u, metrics.smooth(u, np.asarray(s["shear_stress_nominal"]) / r.axial_stress, 0.5), color=c)
    ax[2].plot(u, np.asarray(s["height_change"]) * 1e3, color=c)
ax[0].set_xlabel("porosity of the layer [-]")
ax[0].set_ylabel("layer mid height [mm]")
ax[0].set_title("specimen at the start of shear", fontsize=10)
ax[0].legend(fontsize=6.5, loc="center right")
ax[1].set_xlabel("shear displacement [mm]")
ax[1].set_ylabel("τ/σ (0.5 mm running mean) [-]")
ax[2].set_xlabel("shear displacement [mm]")
ax[2].set_ylabel("height change [mm]")
for x_ in ax[1:]:
    x_.grid(alpha=0.3)
fig.suptitle("88 × 88 × 56 mm, 3,611 spheres, unbreakable, 150 kPa, 50 mm/s, local damping 0.7 (box halves)", fontsize=10)
fig.tight_layout()
tmp = a.o + ".tmp.png"
fig.savefig(tmp, dpi=110)
os.replace(tmp, a.o)
