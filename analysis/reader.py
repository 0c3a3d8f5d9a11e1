"""The one reader of the engine's shear result files (layout: docs/shear.md, "HDF5 layout").

Everything is returned in SI units, as numpy arrays, exactly as stored; no metric is
computed here (see metrics.py). Missing optional parts (a gradation for monodisperse
specimens, provenance left out) come back empty, never invented.

The reader keys on the file's format_version (docs/shear.md, "Format versions"): a version-1
file may lack the items version 1 added along the way (LATER_ITEMS); they come back empty
(a series column, an attribute: absent). From COMPLETE_LAYOUT_VERSION on every one is
required, and a file of a version above FORMAT_VERSION is refused.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

# The engine's kShearFormatVersion (engine/src/crushbox/io/shear_state.hpp): the newest layout
# this reader knows. A newer file may hold what this reader would drop or misread.
FORMAT_VERSION = 2
# The first version that holds every item version 1 added along the way; files of version 1,
# from engines that added those items without a bump, may lack any of them.
COMPLETE_LAYOUT_VERSION = 2
# Those items in a result file: groups, series columns, a snapshot's particle column, the
# root attribute (attributes as "@name").
LATER_SERIES_COLUMNS = ("shear_stress_lower_box", "wall_work", "damping_work")
LATER_ITEMS = ("/crush_events", "/crushing", "/stress_history", "/@prepared_stiffness_scale",
               "particles/parent") + tuple(f"/series/{c}" for c in LATER_SERIES_COLUMNS)
# Every column of a (non-empty) series from COMPLETE_LAYOUT_VERSION on.
SERIES_COLUMNS = (
    "step", "time", "stage", "shear_displacement", "shear_stress_nominal", "shear_stress_corrected",
    "shear_stress_lower_box", "axial_stress", "height", "height_change", "porosity", "particle_count",
    "kinetic_energy", "unbalanced_force_ratio", "coordination", "inertial_number", "platen_contacts",
    "outside", "wall_work", "damping_work", "crush_events",
)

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
    particles: dict[str, np.ndarray]  # id, x, r, generation, parent (a version-1 file may lack it)


@dataclass
class ShearResult:
    path: Path
    format_version: int  # the file's layout version, 1 to FORMAT_VERSION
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
    # inertial number of the smallest particles (empty only where a version-1 file lacks them)
    crushing_summary: dict = field(default_factory=dict)
    # /stress_history: every original's id, diameter [m] and largest octahedral shear stress
    # in shear q_max [Pa] (empty only where a version-1 file lacks it)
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


def _format_version(path: Path, attrs: dict) -> int:
    v = attrs.get("format_version")
    if v is None:
        raise ValueError(f"{path}: no attribute format_version")
    if not isinstance(v, int) or v < 1:
        raise ValueError(f"{path}: attribute format_version = {v!r} is not a version "
                         f"(this reader knows 1 to {FORMAT_VERSION})")
    if v > FORMAT_VERSION:
        raise ValueError(f"{path}: attribute format_version = {v}: written by a newer engine (this reader "
                         f"knows versions 1 to {FORMAT_VERSION}); update the analysis")
    return v


def _lacks_later_item(path: Path, version: int, present: bool, item: str) -> bool:
    """Whether the file lacks `item`, one of LATER_ITEMS: only a version-1 file may; from
    COMPLETE_LAYOUT_VERSION on a missing one is an error naming it."""
    if present:
        return False
    if version < COMPLETE_LAYOUT_VERSION:
        return True
    raise ValueError(f"{path}: {item} missing (required from format_version {COMPLETE_LAYOUT_VERSION}; "
                     f"the file has {version})")


def _series(path: Path, f, version: int) -> dict[str, np.ndarray]:
    s = _datasets(f["series"])
    if version >= COMPLETE_LAYOUT_VERSION and s:
        missing = [c for c in SERIES_COLUMNS if c not in s]
        if missing:
            raise ValueError(f"{path}: /series lacks {', '.join(missing)} (format_version {version})")
    return s


def _snapshot(g, version: int) -> Snapshot:
    a = _attrs(g)
    particles = _datasets(g["particles"])
    _lacks_later_item(Path(g.file.filename), version, "parent" in particles, f"{g.name}/particles/parent")
    return Snapshot(
        target_displacement=float(a.get("target_displacement", np.nan)),
        shear_displacement=float(a["shear_displacement"]),
        step=int(a["step"]),
        contacts=_datasets(g["contacts"]) if "contacts" in g else {},  # /final has none
        particles=particles,
    )


def _group(path: Path, f, version: int, name: str) -> h5py.Group | None:
    """The group /name, or None where a version-1 file lacks it."""
    present = name in f and isinstance(f[name], h5py.Group)
    return None if _lacks_later_item(path, version, present, f"/{name}") else f[name]


def _crush_events(path: Path, f, version: int) -> dict[str, np.ndarray]:
    g = _group(path, f, version, "crush_events")
    if g is not None:
        ev = _datasets(g)
        missing = [k for k in CRUSH_EVENT_FIELDS if k not in ev]
        if missing:
            raise ValueError(f"{path}: /crush_events lacks {', '.join(missing)}")
        return ev
    # A version-1 result of an engine without crushing: no events.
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
        version = _format_version(path, attrs)
        _lacks_later_item(path, version, "prepared_stiffness_scale" in attrs, "/@prepared_stiffness_scale")
        config = json.loads(attrs["config"])
        snaps = [_snapshot(f["snapshots"][k], version) for k in sorted(f["snapshots"])]
        crushing = _group(path, f, version, "crushing")
        history = _group(path, f, version, "stress_history")
        return ShearResult(
            path=path,
            format_version=version,
            config=config,
            seed=int(attrs["seed"]),
            dt=float(attrs["dt"]),
            box_width=float(attrs["box_width"]),
            box_height=float(attrs["box_height"]),
            attrs=attrs,
            series=_series(path, f, version),
            servo=_attrs(f["servo"]),
            consolidation=_attrs(f["consolidation"]),
            gradation=_datasets(f["gradation"]) if "gradation" in f else {},
            snapshots=snaps,
            final=_snapshot(f["final"], version),
            crush_events=_crush_events(path, f, version),
            provenance=_attrs(f["provenance"]) if "provenance" in f else {},  # --no-provenance
            crushing_summary=_attrs(crushing) if crushing is not None else {},
            stress_history=_datasets(history) if history is not None else {},
        )
