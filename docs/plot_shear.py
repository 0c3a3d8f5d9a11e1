#!/usr/bin/python3
"""Plots tau/sigma, the height change, the platen stress and (with crushing) the fraction of
original particles crushed against shear displacement for crushbox shear result files or
checkpoints of running shears (docs/shear.md), and prints the numbers docs/shear_results.md
quotes.

    /usr/bin/python3 docs/plot_shear.py OUT.png RESULT_150.h5 RESULT_300.h5 ...
    /usr/bin/python3 docs/plot_shear.py OUT.png GRADED.h5=graded UNIFORM.h5=uniform   (legend suffixes)
"""
import json
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def summary(path):
    f = h5py.File(path, "r")
    s = f["series"]
    if "servo" in f:  # a result file
        sv = f["servo"].attrs
        sig, servo_mean, servo_max = sv["target_axial_stress"], sv["mean_abs_deviation"], sv["max_abs_deviation"]
    else:  # a checkpoint of a running shear (state file): the series so far
        st = f["state"].attrs
        sig = json.loads(f.attrs["config"])["axial_stress_kPa"] * 1e3
        servo_mean, servo_max = st["servo_sum_abs"] / max(1, st["servo_count"]), st["servo_max_abs"]
    u = s["shear_displacement"][:] * 1e3
    ratio = s["shear_stress_nominal"][:] / sig
    dh = s["height_change"][:] * 1e3
    tail = u >= u[-1] - 2.0  # residual: mean over the last 2 mm
    c = f["consolidation"].attrs
    crush = json.loads(f.attrs["config"]).get("crushing", {"unbreakable": True})
    label = "unbreakable" if crush["unbreakable"] else f"q0 = {crush['q0_MPa']:.2f} MPa"
    crushed = s["crush_events"][:, 0] / c["particles"]
    out = dict(sigma_kPa=sig / 1e3, group=label, crushed=crushed, crushed_final=crushed[-1],
               events=s["crush_events"][-1].tolist(), count_final=int(s["particle_count"][-1]), u=u, ratio=ratio, dh=dh, axial=s["axial_stress"][:] / sig,
               peak=ratio.max(), u_peak=u[ratio.argmax()], residual=ratio[tail].mean(), dh_final=dh[-1],
               porosity=c["porosity"], coordination=c["coordination"], particles=int(c["particles"]),
               servo_mean=servo_mean, servo_max=servo_max, partial="servo" not in f)
    if "provenance" in f:
        p = f["provenance"].attrs
        txt = lambda v: v.decode() if isinstance(v, bytes) else str(v)
        out.update(start=txt(p["start_utc"]), end=txt(p["end_utc"]), threads=int(p["threads"]))
    return out


def main():
    png, args = sys.argv[1], sys.argv[2:]
    files = [a.split("=", 1) if "=" in a else [a, ""] for a in args]
    runs = [dict(summary(p), suffix=f", {tag}" if tag else "") for p, tag in files]
    breakable = any(r["group"] != "unbreakable" for r in runs)
    fig, ax = plt.subplots(4 if breakable else 3, 1, figsize=(6.5, 12 if breakable else 9), sharex=True)
    for r in runs:
        lab = f"{r['group']}, {r['sigma_kPa']:.0f} kPa{r['suffix']}" + (" (running)" if r["partial"] else "")
        ax[0].plot(r["u"], r["ratio"], label=lab)
        ax[1].plot(r["u"], r["dh"], label=lab)
        ax[2].plot(r["u"], r["axial"], label=lab)
        if breakable:
            ax[3].plot(r["u"], 100 * r["crushed"], label=lab)
        print(f"{lab}: N {r['particles']}, porosity {r['porosity']:.4f}, coordination {r['coordination']:.2f}, "
              f"peak tau/sigma {r['peak']:.3f} at {r['u_peak']:.2f} mm, residual (last 2 mm) {r['residual']:.3f}, "
              f"final height change {r['dh_final']:.3f} mm, servo mean |dev| {100 * r['servo_mean']:.2f} %, "
              f"max {100 * r['servo_max']:.1f} %" + (f", {r['start']} .. {r['end']}, {r['threads']} thread(s)"
                                                      if "start" in r else "")
              + f", up to {r['u'][-1]:.2f} mm: crushed originals {100 * r['crushed_final']:.1f} %, crush events by "
                f"generation {r['events']}, particles {r['count_final']}")
    ax[0].set_ylabel("τ / σ (nominal area)")
    ax[1].set_ylabel("height change [mm]")
    ax[2].set_ylabel("σ_platen / σ_target")
    if breakable:
        ax[3].set_ylabel("originals crushed [%]")
    ax[-1].set_xlabel("shear displacement [mm]")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend()
    ax[0].set_title("crushbox direct shear, 5 mm spheres" + ("" if breakable else ", unbreakable"))
    fig.tight_layout()
    fig.savefig(png, dpi=120)


if __name__ == "__main__":
    main()
