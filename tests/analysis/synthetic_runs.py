"""Synthetic run summaries (the layout of analysis.summarise) of a "paper-like" world built
so that every claim C1–C14 holds, with knobs to break each one, replicated over seeds (with
optional noise on the numbers the claims read). No engine involved.

Units as in the summaries: m, Pa, N; fractions [-].
"""
from __future__ import annotations

import copy
import math

import numpy as np

from analysis import metrics
from analysis.claims.runs import RunData

GROUPS = {"unbreakable": None, "q3.00": 3.0, "q3.75": 3.75, "q4.50": 4.5, "q5.00": 5.0, "q5.50": 5.5}
SIGMAS = (150.0, 200.0, 250.0, 300.0)
N0 = 3600
D = 17.6e-3          # total shear displacement [m]
U = np.linspace(0.0, D, 353)
P = 0.8              # unbreakable peak tau/sigma
U_PEAK = 6e-3        # unbreakable peak displacement [m]
F3 = {150.0: 0.75, 200.0: 0.85, 250.0: 0.93, 300.0: 0.96}   # crushed fraction at q0 = 3 MPa
FACTOR = {3.0: 1.0, 3.75: 0.5, 4.5: 0.2, 5.0: 0.08, 5.5: 0.05}
TWICE3 = {150.0: 0.1, 200.0: 0.15, 250.0: 0.2, 300.0: 0.25}


def g(u):
    """Shape of the unbreakable curve: 1 at U_PEAK, softening after."""
    x = np.asarray(u) / U_PEAK
    return x * np.exp(1 - x)


def onset(q, sigma):
    """Onset [m]: earlier for weaker particles and for higher stress."""
    return (1.0 + 1.2 * (q - 3.0) + (300.0 - sigma) / 150.0 * (0.5 + 0.4 * (5.5 - q))) * 1e-3


def crushed(q, sigma):
    return F3[sigma] * FACTOR[q]


def contraction_mm(q, sigma):
    c55 = 7.0 + 0.3 * (sigma - 150.0) / 50.0
    c3 = 8.0 + 2.0 * (sigma - 150.0) / 50.0
    if q is None:
        return 6.5 + 0.05 * (sigma - 150.0) / 50.0
    return c55 + (5.5 - q) / 2.5 * (c3 - c55)


def summary(group: str, sigma: float) -> dict:
    q = GROUPS[group]
    s_pa = sigma * 1e3
    tau_ref = P * s_pa * g(U)
    if q is None:
        tau, F, twice, events, on = tau_ref, 0.0, 0.0, 0, None
        cum = np.zeros(len(U), dtype=int)
    else:
        on = onset(q, sigma)
        # the stress stops rising where crushing starts and softens by `drop`
        drop = 0.2 + 0.3 * (5.5 - q) / 2.5
        frozen = P * s_pa * g(on) * (1 - drop * (1 - np.exp(-(U - on) / 0.5e-3)))
        tau = np.where(U > on, frozen, tau_ref)
        F = crushed(q, sigma)
        twice = TWICE3[sigma] * FACTOR[q]
        events = int(round(N0 * (F + twice)))
        cum = np.round(events * np.clip((U - on) / (D - on), 0, 1)).astype(int)
    tp, up = metrics.peak(U, tau, 0.5e-3)
    dh_final = -contraction_mm(q, sigma) * 1e-3
    a_end = 0.25 - 0.15 * F
    fn_mean = 4.0 * sigma / 150.0
    def snap(frac, a_n, f0):
        fit = {"f0_N": f0, "a": a_n, "theta_a_deg": 75.0}
        return {"target_displacement_m": frac * 0.088, "shear_displacement_m": frac * 0.088,
                "displacement_fraction": frac, "contacts": 6000,
                "mean_normal_force_N": f0, "mean_tangential_force_N": 0.25 * f0,
                "mean_normal_force_originals_N": f0, "normal_force_p90_N": 2 * f0,
                "anisotropy": {"normal": {"xz": dict(fit), "xy": dict(fit, a=a_n / 1.5)},
                               "tangential": {"xz": dict(fit, f0_N=f0 / 4), "xy": dict(fit, f0_N=f0 / 4, a=a_n / 1.5)}}}
    strong = 1.5 - 0.5 * F
    return {
        "format": "crushbox.shear_summary", "format_version": 1, "seed": 1,
        "sigma_kPa": sigma, "axial_stress_Pa": s_pa, "unbreakable": q is None, "q0_MPa": q,
        "weibull_modulus": 3.3, "box_width_m": 0.088, "box_height_m": 0.056,
        "particles": {"original_count": N0, "final_count": N0 + 3 * events},
        "peak": {"tau_Pa": tp, "displacement_m": up, "ratio": tp / s_pa},
        "residual": {"tau_Pa": float(metrics.residual(U, tau)), "ratio": 0.0},
        "height_change": {"final_m": dh_final, "min_m": dh_final, "max_m": 0.0},
        "crushing": {"events": events, "events_by_generation": [int(N0 * F), events - int(N0 * F), 0, 0],
                     "onset_displacement_m": on, "first_event_displacement_m": None if on is None else on / 4,
                     "first_step_events": 0, "crushed_fraction": F, "crushed_twice_fraction": twice},
        "servo": {"mean_abs_deviation": 0.004}, "inertial_number": {"mean": 4e-4, "median": 4e-4, "max": 8e-4},
        "engine_balances": {"damping_work_fraction": 0.02}, "shear_velocity_mm_s": 50.0, "local_damping": 0.3,
        "snapshots": [snap(0.0, 0.3, fn_mean), snap(0.1, (0.3 + a_end) / 2, fn_mean * strong * 1.2),
                      snap(0.2, a_end, fn_mean * strong)],
        "crush_spatial": {"events": events, "either": 0.6 if events else None,
                          "uniform_either": 0.27 if events else None, "diagonal": 0.4, "shear_plane": 0.3,
                          "enrichment_either": 0.6 / 0.27 if events else None},
        "curves": {"shear_displacement_m": U.tolist(), "shear_stress_Pa": tau.tolist(),
                   "height_change_m": (dh_final * U / D).tolist(),
                   "crush_events_total": cum.tolist(), "crushed_originals": cum.tolist()},
    }


def world(groups=GROUPS, sigmas=SIGMAS, seeds=(1, 2, 3)) -> list[RunData]:
    """Every (group, sigma, seed) run of the passing world, as the checker's RunData; every
    seed is the same deterministic world (zero scatter) until noise() is applied."""
    return [RunData(name=f"{gname}_s{s:g}" + ("" if n == seeds[0] else f"_seed{n}"), group=gname, sigma_kPa=s,
                    q0_MPa=GROUPS[gname], seed=n, s=summary(gname, s), kind="main" if n == seeds[0] else "ensemble")
            for n in seeds for gname in groups for s in sigmas]


def find(runs: list[RunData], group: str, sigma: float, seed: int | None = None) -> RunData:
    """The run of (group, sigma) of `seed` (the first seed if None)."""
    return next(r for r in runs if r.group == group and r.sigma_kPa == sigma and (seed is None or r.seed == seed))


def find_all(runs: list[RunData], group: str, sigma: float) -> list[RunData]:
    """The runs of (group, sigma), every seed: a mutation that must hold for the ensemble."""
    return [r for r in runs if r.group == group and r.sigma_kPa == sigma]


# Noise on the numbers the claims read, per seed, at a scatter set relative to the world's
# own differences: sd of peak tau/sigma 0.01 (the groups differ by 0.02-0.2), of height
# change 0.1 mm (groups 0.2-3 mm apart), of crushed fractions 0.005, of onsets 0.1 mm.
NOISE = {"peak_ratio": 0.01, "dh_mm": 0.1, "fraction": 0.005, "onset_mm": 0.1}


def noise(runs: list[RunData], rng: np.random.Generator, scale: float = 1.0) -> list[RunData]:
    """A copy of runs with independent noise (NOISE × scale) on peak, height, crushed
    fractions and onset of every run."""
    out = copy.deepcopy(runs)
    for r in out:
        s = r.s
        dp = rng.normal(0, NOISE["peak_ratio"] * scale)
        s["peak"]["ratio"] += dp
        s["peak"]["tau_Pa"] += dp * s["axial_stress_Pa"]
        s["height_change"]["final_m"] += rng.normal(0, NOISE["dh_mm"] * scale) * 1e-3
        if r.breakable:
            s["crushing"]["crushed_fraction"] = float(np.clip(s["crushing"]["crushed_fraction"]
                                                              + rng.normal(0, NOISE["fraction"] * scale), 0, 1))
            if s["crushing"]["onset_displacement_m"] is not None:
                s["crushing"]["onset_displacement_m"] += rng.normal(0, NOISE["onset_mm"] * scale) * 1e-3
    return out


def with_seed(run: RunData, seed: int) -> RunData:
    r = copy.deepcopy(run)
    r.kind, r.seed, r.name = "seed", seed, f"{run.name}_seed{seed}"
    return r
