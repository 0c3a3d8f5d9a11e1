"""The one reader of the engine's shear result files (layout: docs/shear.md, "HDF5 layout").

Everything is returned in SI units, as numpy arrays, exactly as stored; no metric is
computed here (see metrics.py). Missing optional parts (a gradation for monodisperse
specimens, crush events for unbreakable runs) come back empty, never invented.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

CRUSH_EVENT_FIELDS = (
    "step", "shear_displacement", "parent_id", "child_ids", "position", "diameter",
    "q", "q_lim", "generation", "growth_work", "kinetic_energy_injected", "max_overlap_ratio",
)


@dataclass
class Snapshot:
    target_displacement: float  # [m]
    shear_displacement: float   # [m]
    step: int
    contacts: dict[str, np.ndarray]   # id_i, id_j, wall, point, normal, fn, ft, moment, overlap
    particles: dict[str, np.ndarray]  # id, x, r, generation (and parent when written)


@dataclass
class ShearResult:
    path: Path
    config: dict
    seed: int
    dt: float            # [s]
    box_width: float     # [m]
    box_height: float    # [m]
    attrs: dict
    series: dict[str, np.ndarray]
    servo: dict
    consolidation: dict
    gradation: dict[str, np.ndarray]          # empty for monodisperse specimens
    snapshots: list[Snapshot]
    final: Snapshot
    crush_events: dict[str, np.ndarray]       # every field of CRUSH_EVENT_FIELDS, 0 rows if none
    provenance: dict = field(default_factory=dict)
    # /crushing attributes: mass and volume balances, energy bookkeeping, growing children,
    # inertial number of the smallest particles (empty for results of older engines).
    crushing_summary: dict = field(default_factory=dict)
    # /stress_history: every original's id, diameter [m] and largest octahedral shear stress
    # in shear q_max [Pa] (empty for results of engines without stress histories)
    stress_history: dict[str, np.ndarray] = field(default_factory=dict)

    # Convenience views of the resolved config (the engine echoes every key).
    @property
    def axial_stress(self) -> float:
        """Target axial stress [Pa]."""
        return float(self.servo.get("target_axial_stress", self.config["axial_stress_kPa"] * 1e3))

    @property
    def crushing(self) -> dict:
        return self.config.get("crushing", {"unbreakable": True})

    @property
    def unbreakable(self) -> bool:
        return bool(self.crushing.get("unbreakable", True))

    @property
    def q0(self) -> float | None:
        """Characteristic strength q0 [Pa], None for unbreakable runs."""
        return None if self.unbreakable else float(self.crushing["q0_MPa"]) * 1e6

    @property
    def original_count(self) -> int:
        """Number of original (generation 0) particles at the start of shear."""
        return int(self.consolidation["particles"])


def _attrs(obj) -> dict:
    out = {}
    for k, v in obj.attrs.items():
        if isinstance(v, bytes):
            v = v.decode()
        elif isinstance(v, np.generic):
            v = v.item()
        out[k] = v
    return out


def _datasets(group) -> dict[str, np.ndarray]:
    return {k: group[k][()] for k in group if isinstance(group[k], h5py.Dataset)}


def _snapshot(g) -> Snapshot:
    a = _attrs(g)
    return Snapshot(
        target_displacement=float(a.get("target_displacement", np.nan)),
        shear_displacement=float(a["shear_displacement"]),
        step=int(a["step"]),
        contacts=_datasets(g["contacts"]) if "contacts" in g else {},
        particles=_datasets(g["particles"]),
    )


def _crush_events(f) -> dict[str, np.ndarray]:
    if "crush_events" in f and isinstance(f["crush_events"], h5py.Group):
        ev = _datasets(f["crush_events"])
        missing = [k for k in CRUSH_EVENT_FIELDS if k not in ev]
        if missing:
            raise ValueError(f"{f.filename}: /crush_events lacks {', '.join(missing)}")
        return ev
    # A result of an engine without crushing: no events.
    empty = {k: np.zeros(0) for k in CRUSH_EVENT_FIELDS}
    empty["child_ids"] = np.zeros((0, 4), dtype=np.int64)
    empty["position"] = np.zeros((0, 3))
    return empty


def load_result(path: str | Path) -> ShearResult:
    """Reads a `crushbox shear` result file; raises ValueError naming the file if it is not one."""
    path = Path(path)
    with h5py.File(path, "r") as f:
        attrs = _attrs(f)
        if attrs.get("format") != "crushbox.shear_result":
            raise ValueError(f"{path}: not a crushbox shear result (format = {attrs.get('format')!r})")
        config = json.loads(attrs["config"])
        snaps = [_snapshot(f["snapshots"][k]) for k in sorted(f["snapshots"])]
        return ShearResult(
            path=path,
            config=config,
            seed=int(attrs["seed"]),
            dt=float(attrs["dt"]),
            box_width=float(attrs["box_width"]),
            box_height=float(attrs["box_height"]),
            attrs=attrs,
            series=_datasets(f["series"]),
            servo=_attrs(f["servo"]),
            consolidation=_attrs(f["consolidation"]),
            gradation=_datasets(f["gradation"]) if "gradation" in f else {},
            snapshots=snaps,
            final=_snapshot(f["final"]),
            crush_events=_crush_events(f),
            provenance=_attrs(f["provenance"]) if "provenance" in f else {},
            crushing_summary=_attrs(f["crushing"]) if "crushing" in f else {},
            stress_history=_datasets(f["stress_history"]) if "stress_history" in f else {},
        )
