"""Per-run summary of a shear result: every metric of analysis.metrics / analysis.fabric.

    /usr/bin/python3 -m analysis.summarise RESULT.h5 -o SUMMARY.json [--params claims.yaml]

Units are in the key names (_m, _Pa, _N, _s, _deg; fractions and ratios are [-]). The
analysis parameters (smoothing window, residual fraction, band widths) come from the
`analysis` section of config/claims.yaml, so that the summaries and the claims measure the
same thing; the summary records the values it used. Written atomically (tmp, then rename).
Bad input: one line naming the file on stderr, exit status 2.
"""
from __future__ import annotations

import argparse
import math
import sys
from datetime import datetime
from pathlib import Path

import numpy as np

from analysis import fabric, metrics
from analysis.atomic import write_json_atomic
from analysis.config import load_config
from analysis.reader import ShearResult, Snapshot, load_result

SUMMARY_FORMAT = "crushbox.shear_summary"
SUMMARY_VERSION = 1
ROSE_FORCES = ("normal", "tangential")
# every projection fabric.rose knows: x–z and y–z are the vertical sections the paper's Figs.
# 13–14 describe (docs/claims.md, C12), x–y the horizontal one
ROSE_PLANES = fabric.PLANES


def _f(x):
    """JSON-safe float (NaN/inf become null)."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def snapshot_fabric(snap: Snapshot, box_width: float) -> dict:
    """Fabric numbers of one snapshot: contact count, mean forces [N], and the Fourier fit
    (f0 [N], a [-], theta_a [deg]) of the mean-force rose for each force and projection."""
    c = fabric.contact_forces(snap)
    orig = fabric.original_contacts(snap)
    out = {"target_displacement_m": _f(snap.target_displacement),
           "shear_displacement_m": _f(snap.shear_displacement),
           "displacement_fraction": _f(snap.shear_displacement / box_width),
           "contacts": int(len(c["fn"])),
           "mean_normal_force_N": _f(c["fn"].mean()) if len(c["fn"]) else None,
           "mean_tangential_force_N": _f(c["ft"].mean()) if len(c["ft"]) else None,
           # C13's measure: force between originals, which new fragment contacts cannot dilute
           "original_contacts": int(np.count_nonzero(orig)),
           "mean_normal_force_originals_N": _f(c["fn"][orig].mean()) if np.any(orig) else None,
           "normal_force_p90_N": _f(np.percentile(c["fn"], 90)) if len(c["fn"]) else None,
           "anisotropy": {}}
    for force, vals in zip(ROSE_FORCES, (c["fn"], c["ft"])):
        out["anisotropy"][force] = {}
        for plane in ROSE_PLANES:
            try:
                f0, a, th = fabric.fourier_anisotropy(*fabric.rose(c["normal"], vals, plane))
                fit = {"f0_N": _f(f0), "a": _f(a), "theta_a_deg": _f(math.degrees(th))}
            except ValueError:  # fewer than 3 non-empty sectors: no fit, not a fake one
                fit = None
            out["anisotropy"][force][plane] = fit
    return out


def _wall_time(prov: dict) -> float | None:
    try:
        t0, t1 = (datetime.fromisoformat(prov[k].replace("Z", "+00:00"))
                  for k in ("start_utc", "end_utc"))
    except (KeyError, ValueError, AttributeError):
        return None
    return (t1 - t0).total_seconds()


def _engine_balances(c: dict) -> dict | None:
    if not c:
        return None
    out = {
        "mass_balance": _f(c["mass_final"] / c["mass_initial"] - 1.0),
        "volume_balance_with_growing": _f((c["volume_final"] + c["missing_volume"]) / c["volume_initial"] - 1.0),
        "growing_children": int(c["growing_children"]),
        "wall_work_J": _f(c["wall_work"]),
        "damping_work_fraction": _f(metrics.damping_work_fraction(c)),
        "growth_work_J": _f(c["growth_work_total"]),
        "kinetic_energy_injected_total_J": _f(c["kinetic_energy_injected_total"]),
        "kinetic_energy_injected_max_J": _f(c["kinetic_energy_injected_max"]),
        "smallest_diameter_m": _f(c["smallest_diameter"]),
        "smallest_inertial_number": _f(c["smallest_inertial_number"]),
    }
    return out


def _inertial(s: dict) -> dict | None:
    """Mean, median and max inertial number over the shear (None without the column)."""
    if "inertial_number" not in s:
        return None
    i = np.asarray(s["inertial_number"], dtype=float)
    i = i[np.isfinite(i)]
    if not i.size:
        return None
    return {"mean": _f(i.mean()), "median": _f(np.median(i)), "max": _f(i.max())}


def _specimen(initial: dict | None, box_width: float, params: dict) -> dict | None:
    """Porosity profile of the specimen at the start of shear (is it uniform in height?).
    Layer thickness and lateral margin scale with the largest particle (config/claims.yaml)."""
    if initial is None or len(initial["r"]) == 0:
        return None
    x, r = np.asarray(initial["x"], dtype=float), np.asarray(initial["r"], dtype=float)
    d_max = 2 * float(r.max())
    p = metrics.porosity_profile(x, r, box_width, params["porosity_layer_diameters"] * d_max,
                                 params["porosity_margin_diameters"] * d_max)
    return {"layer_mid_height_m": p["mid_height_m"], "layer_porosity": p["porosity"],
            "interior_porosity_range": _f(p["interior_range"])}


def _peak_residual(u: np.ndarray, tau: np.ndarray, sigma: float, params: dict) -> dict:
    """Peak (on the curve smoothed over `smooth_mm`) and residual (mean over the last
    `residual_fraction` of the displacement) of one shear-stress column [Pa], and τ/σ of each."""
    tau_peak, u_peak = metrics.peak(u, tau, params["smooth_mm"] * 1e-3)
    tau_res = metrics.residual(u, tau, params["residual_fraction"])
    return {"peak": {"tau_Pa": _f(tau_peak), "displacement_m": _f(u_peak),
                     "ratio": _f(metrics.stress_ratio(tau_peak, sigma)), "raw_tau_Pa": _f(tau.max())},
            "residual": {"tau_Pa": _f(tau_res), "ratio": _f(metrics.stress_ratio(tau_res, sigma))}}


def _stress_history(r: ShearResult, params: dict) -> dict | None:
    h = r.stress_history
    if not h:
        return None
    c = r.crushing
    m, d0 = float(c.get("weibull_modulus", 3.3)), float(c.get("d0_mm", 3.0)) * 1e-3
    q = np.asarray(h["q_max"], dtype=float)
    return {"originals": int(len(q)), "q_max_median_Pa": _f(np.median(q)),
            "weibull_crushed_fraction": {
                f"{q0:.2f}": _f(metrics.weibull_crushed_fraction(q, h["diameter"], q0 * 1e6, m, d0))
                for q0 in params["stress_history_q0_MPa"]}}


def summarise(r: ShearResult, params: dict) -> dict:
    """The summary dict of one result (see the module docstring for units)."""
    s = r.series
    if "stage" in s and np.any(s["stage"] >= 3):
        # only the shear stage (3 shear, 4 done) if other stages were ever written
        keep = np.asarray(s["stage"]) >= 3
        s = {k: v[keep] for k, v in s.items()}
    u = np.asarray(s["shear_displacement"], dtype=float)
    if len(u) == 0:
        raise ValueError(f"{r.path}: empty /series (shear not run?)")
    tau = np.asarray(s["shear_stress_nominal"], dtype=float)
    sigma = r.axial_stress
    stress = _peak_residual(u, tau, sigma, params)
    lower = s.get("shear_stress_lower_box")  # a version-1 file may lack it (analysis/reader.py)
    ev = r.crush_events
    # The first series row is written after the first step of shear.
    first_step = int(np.asarray(s["step"])[0]) if "step" in s else -1
    n0 = r.original_count
    crush_cum = np.asarray(s.get("crush_events", np.zeros((len(u), 4))), dtype=np.int64).reshape(len(u), -1)
    final_d = 2 * np.asarray(r.final.particles["r"], dtype=float)
    initial = r.snapshots[0].particles if r.snapshots else None
    crushing = r.crushing
    ramp_mm = float((r.config.get("shear") or {}).get("ramp_mm", 0.0))
    scale = (r.config.get("contact") or {}).get("stiffness_scale", 1.0)
    out = {
        "format": SUMMARY_FORMAT, "format_version": SUMMARY_VERSION,
        "result": str(r.path), "seed": r.seed,
        "sigma_kPa": _f(r.config.get("axial_stress_kPa", sigma / 1e3)),
        "axial_stress_Pa": _f(sigma),
        "unbreakable": r.unbreakable,
        "q0_MPa": None if r.unbreakable else _f(crushing["q0_MPa"]),
        "weibull_modulus": _f(crushing.get("weibull_modulus", 3.3)),
        "shear_velocity_mm_s": _f(r.config.get("shear", {}).get("velocity_mm_s")),
        "shear_ramp_mm": _f(ramp_mm),
        # PFC local damping while shearing as the run's config gives it (None where the config
        # leaves it to the engine's default): the claims' damping gate is measured per alpha.
        "local_damping": _f(r.config.get("shear", {}).get("local_damping")),
        # α of the crushing zone (growing children and their listed neighbours), which the
        # engine defaults to the local damping
        "crush_damping": _f((r.config.get("shear") or {}).get("crush_damping",
                                                              (r.config.get("shear") or {}).get("local_damping"))),
        # The protocol the claims page states: stiffness scale (1 where the engine has no such
        # key) and the children's growth duration, crushing.growth_ms (None where a version-1
        # result's config gave a step count).
        "stiffness_scale": _f(scale),
        # the scale the specimen was prepared at, which a shear may soften (docs/shear.md,
        # "Softening a prepared specimen"); the run's own where a version-1 file lacks it (the
        # reader requires it from reader.COMPLETE_LAYOUT_VERSION on)
        "prepared_stiffness_scale": _f(r.attrs.get("prepared_stiffness_scale", scale)),
        "growth_duration_s": None if r.unbreakable or crushing.get("growth_ms") is None
        else _f(crushing["growth_ms"] * 1e-3),
        "box_width_m": r.box_width, "box_height_m": r.box_height,
        "params": dict(params),
        "particles": {"original_count": n0, "final_count": int(len(final_d))},
        "consolidation": {k: v if isinstance(v, int) else _f(v) for k, v in r.consolidation.items()},
        "peak": stress["peak"], "residual": stress["residual"],
        # the same of the stress carried across the shear plane into the fixed lower half
        # (docs/shear.md, "Damping while shearing"); None where a version-1 file lacks the column
        "lower_box": None if lower is None else _peak_residual(u, np.asarray(lower, dtype=float), sigma, params),
        "height_change": metrics.height_change_stats(s["height_change"]),
        "crushing": {
            "events": int(len(ev["generation"])),
            "events_by_generation": metrics.counts_by_generation(ev["generation"], 4),
            # The onset of the claims is collective; the first event is context only.
            "onset_displacement_m": _f(metrics.collective_onset(
                ev["shear_displacement"], ev["generation"], ev["step"], first_step, n0,
                params["onset_fraction"])),
            "onset_fraction": params["onset_fraction"],
            "onset_originals": metrics.onset_count(n0, params["onset_fraction"]),
            "first_event_displacement_m": _f(metrics.crushing_onset(ev["shear_displacement"])),
            "first_step_events": metrics.first_step_crushes(ev["step"], first_step),
            "later_onset_displacement_m": _f(metrics.later_crushing_onset(
                ev["shear_displacement"], ev["step"], first_step)),
            "crushed_fraction": metrics.crushed_fraction(ev["generation"], n0),
            # at each snapshot's target displacement (the paper's 8.8 and 17.6 mm by default)
            "crushed_fraction_by": [
                {"displacement_m": _f(sn.target_displacement),
                 "fraction": metrics.crushed_fraction_by(ev["shear_displacement"], ev["generation"], n0,
                                                         sn.target_displacement)}
                for sn in r.snapshots],
            "crushed_twice_fraction": metrics.crushed_twice_fraction(
                ev["parent_id"], ev["child_ids"], ev["generation"], n0),
            "children_can_crush": (None if r.unbreakable or initial is None else metrics.children_can_crush(
                2 * np.asarray(initial["r"], dtype=float)[np.asarray(initial["generation"]) == 0],
                crushing["d_lim_mm"] * 1e-3 if "d_lim_mm" in crushing else None)),
            "growth_work_J": _f(np.sum(ev["growth_work"])),
            "kinetic_energy_injected_J": _f(np.sum(ev["kinetic_energy_injected"])),
            "max_overlap_ratio": _f(np.max(ev["max_overlap_ratio"])) if len(ev["generation"]) else None,
        },
        "generation_counts": metrics.counts_by_generation(r.final.particles["generation"]),
        "size_classes": {"diameters_mm": [d * 1e3 for d in metrics.GENERATION_DIAMETERS],
                         "lower_edges_mm": (metrics.size_class_edges() * 1e3).tolist(),
                         "counts": metrics.size_class_counts(final_d)},
        "specimen": _specimen(initial, r.box_width, params),
        "snapshots": [snapshot_fabric(sn, r.box_width) for sn in r.snapshots],
        "crush_spatial": metrics.crush_spatial_distribution(
            ev["position"], ev["shear_displacement"], r.box_width, r.box_height / 2, u,
            np.asarray(s["height"], dtype=float), params["diagonal_band_mm"] * 1e-3,
            params["shear_band_mm"] * 1e-3),
        "start": metrics.start_of_shear(u, tau, sigma, ev["shear_displacement"], ev["generation"], ev["position"],
                                        r.box_width, r.box_height / 2, params["trailing_wall_band_mm"] * 1e-3),
        "servo": {k: v if isinstance(v, int) else _f(v) for k, v in r.servo.items()},
        "inertial_number": _inertial(s),
        # coordination 2·C_pp/N at the first step and its mean after the ramp: the contact
        # network the particle stresses come from (docs/protocol.md, "Stiffness")
        "coordination": None if "coordination" not in s else {
            "initial": _f(s["coordination"][0]),
            "mean_after_ramp": _f(metrics.mean_over_shear(u, s["coordination"], 1e-3 * ramp_mm))},
        # Weibull expectation on the originals' stress histories (docs/shear.md, "Stress
        # histories"), per reference q0; on an unbreakable run, the crushing without cascades
        "stress_history": _stress_history(r, params),
        # Solid volume after / before shear: fragments conserve volume once grown (docs/spec.md §2.3).
        "volume_balance": _f(np.sum(final_d ** 3) / np.sum((2 * initial["r"]) ** 3))
        if initial is not None else None,
        # The engine's own balances and energy bookkeeping (/crushing; docs/shear.md): mass
        # final/initial − 1 (exact up to summation rounding), volume incl. growing children,
        # and the kinetic energy injected by crushes against the work of the walls.
        "engine_balances": _engine_balances(r.crushing_summary),
        "wall_time_s": _f(_wall_time(r.provenance)),
        "threads": r.provenance.get("threads"),
        "curves": {"shear_displacement_m": u.tolist(), "shear_stress_Pa": tau.tolist(),
                   "height_change_m": np.asarray(s["height_change"], dtype=float).tolist(),
                   "crush_events_total": crush_cum.sum(axis=1).tolist(),
                   "crushed_originals": crush_cum[:, 0].tolist()},
    }
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Summarise one crushbox shear result (JSON).")
    ap.add_argument("result", type=Path, help="RESULT.h5 of `crushbox shear`")
    ap.add_argument("-o", "--output", required=True, type=Path, help="SUMMARY.json")
    ap.add_argument("--params", type=Path, default=None,
                    help="claims config whose `analysis` section sets the metric parameters "
                         "(default config/claims.yaml)")
    a = ap.parse_args(argv)
    try:
        params = load_config(a.params)["analysis"]
    except (OSError, ValueError, KeyError) as e:
        print(f"summarise: {a.params or 'config/claims.yaml'}: {e}", file=sys.stderr)
        return 2
    try:
        summary = summarise(load_result(a.result), params)
    except (OSError, ValueError, KeyError, TypeError) as e:
        msg = str(e).removeprefix(f"{a.result}: ")  # the reader already names the file
        print(f"summarise: {a.result}: {msg}", file=sys.stderr)
        return 2
    write_json_atomic(summary, a.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
