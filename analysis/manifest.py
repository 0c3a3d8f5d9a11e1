"""The one reader of results/<profile>/manifest.json (docs/pipeline.md, "Manifest"), shared
by the figures, the claims and the rate evidence.

A run entry names its result file (HDF5, read through analysis.reader) and its summary
(JSON of analysis.summarise); paths are relative to the repository root. The numbers a
figure or a verdict reports (peak, residual, inertial number, ...) come from the summary,
where analysis.summarise computed them with analysis.metrics, never recomputed downstream.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from analysis.config import REPO
from analysis.reader import ShearResult, load_result

KINDS = ("main", "ensemble", "validation", "rate", "seed", "scaling")  # docs/pipeline.md
REQUIRED = ("name", "kind", "group", "sigma_kPa", "result")


def resolve(path_text: str) -> Path:
    """Manifest paths are relative to the repository root (absolute ones are kept)."""
    p = Path(path_text)
    return p if p.is_absolute() else REPO / p


@dataclass
class Run:
    name: str
    kind: str
    group: str
    q0_MPa: float | None
    sigma_kPa: float
    seed: int
    shear_velocity_mm_s: float | None
    result: str          # as written in the manifest (relative to the repository root)
    path: Path           # resolved
    summary: str | None = None
    entry: dict = field(default_factory=dict, repr=False)   # the manifest's whole entry
    _loaded: ShearResult | None = field(default=None, repr=False)
    _summary: dict | None = field(default=None, repr=False)

    def load(self) -> ShearResult:
        """The result file (series, snapshots, crush events)."""
        if self._loaded is None:
            self._loaded = load_result(self.path)
        return self._loaded

    def summary_data(self) -> dict:
        """The run's summary (analysis.summarise); SystemExit naming the run if it has none."""
        if self._summary is None:
            if not self.summary:
                raise SystemExit(f"run {self.name}: the manifest names no summary (analysis.summarise)")
            try:
                self._summary = json.loads(resolve(self.summary).read_text(encoding="utf-8"))
            except (OSError, ValueError) as e:
                raise SystemExit(f"run {self.name}: summary {self.summary}: {e}") from None
        return self._summary

    @property
    def velocity_factor(self) -> float | None:
        """The run's shear velocity over the profile's default (None where the manifest says none)."""
        f = self.entry.get("velocity_factor")
        return None if f is None else float(f)


@dataclass
class Manifest:
    path: Path
    profile: str
    commit: str
    description: str
    runs: list[Run]
    raw: dict


def run_of(entry: dict, where: str, i: int) -> Run:
    missing = [k for k in REQUIRED if k not in entry]
    if missing:
        raise SystemExit(f"{where}: runs[{i}] lacks {', '.join(missing)}")
    if entry["kind"] not in KINDS:
        raise SystemExit(f"{where}: runs[{i}] ({entry['name']}): kind {entry['kind']!r} is not one of {KINDS}")
    return Run(name=entry["name"], kind=entry["kind"], group=entry["group"], q0_MPa=entry.get("q0_MPa"),
               sigma_kPa=float(entry["sigma_kPa"]), seed=int(entry.get("seed", 0)),
               shear_velocity_mm_s=entry.get("shear_velocity_mm_s"), result=entry["result"],
               path=resolve(entry["result"]), summary=entry.get("summary"), entry=entry)


def load_manifest(path: str | Path) -> Manifest:
    """The manifest with every run checked (SystemExit naming the file and the run if not)."""
    raw = json.loads(Path(path).read_text(encoding="utf-8"))
    runs = [run_of(r, str(path), i) for i, r in enumerate(raw.get("runs", []))]
    return Manifest(path=Path(path), profile=str(raw.get("profile", "?")), commit=str(raw.get("commit", "?")),
                    description=str(raw.get("description", "")), runs=runs, raw=raw)
