"""Run loading and run gating: the manifest's runs as RunData, and the run checks.

The claims read the main matrix of every seed (kinds `main` and `ensemble`, docs/pipeline.md)
and the seed-scatter runs (kind `seed`); every run is keyed by (group, axial stress, seed),
and one seed's runs at one stress were sheared from that seed's own specimen
(workflow/scripts/runs.py), so comparisons pair them within the seed.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np

from analysis.manifest import resolve

CLAIM_KINDS = ("main", "ensemble", "seed")
UNBREAKABLE = "unbreakable"


@dataclass
class RunData:
    """One run: manifest metadata plus its summary (analysis.summarise)."""
    name: str
    group: str
    sigma_kPa: float
    q0_MPa: float | None
    seed: int
    s: dict
    kind: str = "main"

    @property
    def key(self) -> str:
        """Label of the (group, axial stress) cell, the same for every seed of it."""
        return f"{self.group}_s{self.sigma_kPa:g}"

    @property
    def strength(self) -> float:
        """q0 [MPa] for ordering; unbreakable particles are infinitely strong."""
        return math.inf if self.q0_MPa is None else float(self.q0_MPa)

    @property
    def breakable(self) -> bool:
        return self.q0_MPa is not None

    @property
    def curve_u(self) -> np.ndarray:
        return np.asarray(self.s["curves"]["shear_displacement_m"], dtype=float)

    @property
    def total_displacement(self) -> float:
        return float(self.curve_u[-1])

    @property
    def events(self) -> int:
        return int(self.s["crushing"]["events"])

    @property
    def onset(self) -> float | None:
        """The collective crushing onset [m] (analysis/metrics.py collective_onset)."""
        return self.s["crushing"]["onset_displacement_m"]

    @property
    def originals(self) -> int:
        return int(self.s.get("particles", {}).get("original_count") or 0)

    def snapshot_near(self, fraction: float, tol: float = 0.025) -> dict | None:
        """The snapshot whose displacement/box width is nearest `fraction` (within tol)."""
        best = None
        for sn in self.s.get("snapshots", []):
            d = abs(sn["displacement_fraction"] - fraction)
            if d <= tol and (best is None or d < best[0]):
                best = (d, sn)
        return best[1] if best else None


# The check that concerns only the crushing onset: crushes at the first step of shear are
# part of the paper's protocol (every group starts from one consolidated specimen, SPEC §1)
# and count in every crushed fraction, but many of them decide where the collective onset
# falls.
ONSET_ONLY_CHECK = "first-step crushes"


def run_gates(r: RunData, cfg: dict, uses_onset: bool = True) -> list[str]:
    """Why a run did not test what it claims to (config/claims.yaml `run_checks`), each as
    "<check>: <measured>"; [] if it did. uses_onset=False leaves out the check that matters
    only to a statistic reading the crushing onset (ONSET_ONLY_CHECK)."""
    c = cfg.get("run_checks", {})
    s, out = r.s, []
    missing = [k for k in c.get("required_records", []) if s.get(k) in (None, {}, [])]
    if missing:
        out.append("missing record: " + ", ".join(missing))
    dev = (s.get("servo") or {}).get("mean_abs_deviation")
    lim = c.get("servo_mean_abs_deviation_max")
    if lim is not None and dev is not None and dev > lim:
        out.append(f"servo: mean deviation {dev:.1%} of the axial stress (> {lim:.0%})")
    inum = (s.get("inertial_number") or {}).get("median")
    lim = c.get("inertial_number_max")
    if lim is not None and inum is not None and inum > lim:
        out.append(f"inertial number: median {inum:.3g} (> {lim:.3g}, config/claims.yaml run_checks)")
    # Only where damping's share measures the drag on the shearing: in a breakable run it also
    # takes the energy the crushes and the growth release (config/claims.yaml). The bound is
    # a measurement at one alpha: a run at an alpha without one cannot be judged by it.
    dw = (s.get("engine_balances") or {}).get("damping_work_fraction")
    bounds = {float(a): float(v) for a, v in
              (c.get("unbreakable_damping_work_fraction_max_by_local_damping") or {}).items()}
    if bounds and dw is not None and not r.breakable:
        alpha = s.get("local_damping")
        lim = None if alpha is None else next((v for a, v in bounds.items() if abs(a - alpha) < 1e-9), None)
        if lim is None:
            measured = ", ".join(f"{a:g}" for a in sorted(bounds))
            out.append(f"damping: no bound measured at local damping {'(not recorded)' if alpha is None else f'{alpha:g}'}"
                       f" (measured at {measured})")
        elif dw > lim:
            out.append(f"damping: {dw:.1%} of the wall work at local damping {alpha:g} (> {lim:.1%})")
    cr = s.get("crushing") or {}
    lim = c.get("first_step_crushed_fraction_max")
    if uses_onset and lim is not None and r.breakable and r.originals and cr.get("first_step_events"):
        f = cr["first_step_events"] / r.originals
        if f > lim:
            out.append(f"{ONSET_ONLY_CHECK}: {cr['first_step_events']} at the first step of shear "
                       f"({f:.1%} of the originals, > {lim:.0%})")
    return out


def load_runs(manifest: dict, where: str) -> tuple[list[RunData], list[str]]:
    """RunData of the manifest's runs of CLAIM_KINDS with a readable summary, one per
    (group, stress, seed) (an alias is the same simulation); the others are listed as
    problems (their claims become not evaluable, never invented)."""
    runs, problems, seen = [], [], set()
    entries = sorted(manifest.get("runs", []), key=lambda r: CLAIM_KINDS.index(r["kind"])
                     if r.get("kind", "main") in CLAIM_KINDS else 9)
    for i, r in enumerate(entries):
        kind = r.get("kind", "main")
        if kind not in CLAIM_KINDS:
            continue
        try:
            cell = (r["group"], float(r["sigma_kPa"]), int(r.get("seed", 0)))
            if cell in seen:
                continue
            s = json.loads(resolve(r["summary"]).read_text(encoding="utf-8"))
        except KeyError as e:
            problems.append(f"{where}: run {r.get('name', i)} lacks {e}")
            continue
        except (OSError, ValueError) as e:
            problems.append(f"{where}: run {r.get('name')}: summary {r.get('summary')}: {e}")
            continue
        seen.add(cell)
        runs.append(RunData(name=r["name"], group=r["group"], sigma_kPa=cell[1], q0_MPa=r.get("q0_MPa"),
                            seed=cell[2], s=s, kind=kind))
    return runs, problems


def protocol(runs: list[RunData]) -> dict:
    """What the claims page header states: velocity, inertial number, stiffness scale, local
    damping (and the crushing zone's, of the breakable runs) and growth duration of the profile's runs (ranges over the runs; stiffness scale 1 when the
    summaries do not carry it)."""
    def rng(xs):
        xs = [x for x in xs if x is not None]
        return [min(xs), max(xs)] if xs else None
    return {
        "shear_velocity_mm_s": rng([r.s.get("shear_velocity_mm_s") for r in runs]),
        "inertial_number_median": rng([(r.s.get("inertial_number") or {}).get("median") for r in runs]),
        "stiffness_scale": rng([r.s.get("stiffness_scale", 1.0) for r in runs]),
        "local_damping": rng([r.s.get("local_damping") for r in runs]),
        "crush_damping": rng([r.s.get("crush_damping", r.s.get("local_damping")) for r in runs if r.breakable]),
        "growth_duration_s": rng([r.s.get("growth_duration_s") for r in runs if r.breakable]),
        "seeds": sorted({r.seed for r in runs}),
    }

