#!/usr/bin/python3
"""docs/rate_damping_150kPa.png: tau/sigma (0.5 mm running mean), height change and the
share of the walls' work taken by local damping, for alpha 0.7, 0.35 and 0.1 at 50 and 25 mm/s
(docs/shear.md, "Damping while shearing").

usage: docs/plot_rate_damping.py OUT.png RESULT_DIR
RESULT_DIR holds the `crushbox shear` results named below; each was sheared from the paper
profile's 150 kPa state (config/runs/shear_150kPa.yaml prepared) with shear.velocity_mm_s and
shear.local_damping as in its label."""
import sys
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import h5py, numpy as np
import matplotlib; matplotlib.use("Agg")
import matplotlib.pyplot as plt
from analysis import metrics
runs = [("a70_v50.h5", "α 0.7, 50 mm/s", "#d62728", "-"), ("full_v25.h5", "α 0.7, 25 mm/s", "#d62728", "--"),
        ("a35_v50.h5", "α 0.35, 50 mm/s", "#7f7f7f", "-"),
        ("a10_v50.h5", "α 0.1, 50 mm/s", "#1f77b4", "-"), ("a10_v25.h5", "α 0.1, 25 mm/s", "#1f77b4", "--")]
fig, ax = plt.subplots(1, 3, figsize=(11, 3.6))
for fn, lab, c, ls in runs:
    with h5py.File(Path(sys.argv[2]) / fn, "r") as f:
        s = f["series"]; u = s["shear_displacement"][()]; tau = s["shear_stress_nominal"][()] / 150e3
        dh = s["height_change"][()]
        ax[0].plot(u * 1e3, metrics.smooth(u, tau, 0.5e-3), color=c, ls=ls, label=lab, lw=1)
        ax[1].plot(u * 1e3, dh * 1e3, color=c, ls=ls, label=lab, lw=1)
        if "damping_work" in s:
            m = u > 0.5e-3
            ax[2].plot(u[m] * 1e3, 100 * -s["damping_work"][()][m] / s["wall_work"][()][m], color=c, ls=ls, label=lab, lw=1)
ax[0].set_ylabel("τ/σ (upper box, 0.5 mm running mean)"); ax[1].set_ylabel("height change (mm)")
ax[2].set_ylabel("local damping work / wall work (%)")
for a in ax: a.set_xlabel("shear displacement (mm)"); a.grid(alpha=0.3)
ax[0].legend(fontsize=7); ax[2].legend(fontsize=7)
fig.suptitle("Paper specimen (3,611 spheres), unbreakable, 150 kPa, box-halves damping frame; crushbox b749794 to a6e2787 (the same physics), seed 1", fontsize=8)
fig.tight_layout()
fig.savefig(sys.argv[1], dpi=110, metadata={"Software": None})
