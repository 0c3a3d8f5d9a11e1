"""Contact force fabric: rose diagrams and their second-order Fourier anisotropy (docs/spec.md §2.5).

Angles: in the 'xz' (vertical, along the shear) projection θ = atan2(n_z, n_x), measured from
+x towards +z (θ = 90° is vertical); in the 'yz' (vertical, across the shear) projection
θ = atan2(n_z, n_y), from +y towards +z; in the 'xy' (horizontal) projection θ = atan2(n_y, n_x).
Forces in N.
"""
from __future__ import annotations

import numpy as np

from analysis.reader import Snapshot

_PLANE_AXES = {"xz": (0, 2), "yz": (1, 2), "xy": (0, 1)}
PLANES = tuple(_PLANE_AXES)


def rose(normals: np.ndarray, values: np.ndarray, plane: str,
         sector_deg: float = 10.0) -> tuple[np.ndarray, np.ndarray]:
    """Mean value per direction sector of the contact normals projected onto `plane`.

    normals: C×3 unit contact normals; values: C numbers (e.g. |fn| or |ft| [N]). Each
    contact counts at θ and θ + π (a contact normal has no sign: the rose is centrosymmetric),
    over 360/sector_deg sectors (36 for 10°) of width sector_deg starting at θ = 0.
    Returns (centres [rad], mean value per sector [units of values]); the MEAN, as the
    paper's roses show force magnitude per direction. A sector without contacts is NaN.
    Contacts whose normal is perpendicular to the plane (projection < 1e-9) are left out:
    they have no direction in it.
    """
    if plane not in _PLANE_AXES:
        raise ValueError(f"plane must be one of {', '.join(PLANES)}, got {plane!r}")
    n_sec = int(round(360.0 / sector_deg))
    if n_sec < 2 or abs(n_sec * sector_deg - 360.0) > 1e-9:
        raise ValueError(f"sector_deg must divide 360, got {sector_deg}")
    normals = np.asarray(normals, dtype=float).reshape(-1, 3)
    values = np.asarray(values, dtype=float).reshape(-1)
    a, b = _PLANE_AXES[plane]
    keep = np.hypot(normals[:, a], normals[:, b]) > 1e-9
    theta = np.arctan2(normals[keep, b], normals[keep, a])
    theta = np.concatenate([theta, theta + np.pi]) % (2 * np.pi)
    v = np.concatenate([values[keep], values[keep]])
    width = 2 * np.pi / n_sec
    idx = np.minimum((theta / width).astype(np.int64), n_sec - 1)
    sums = np.bincount(idx, weights=v, minlength=n_sec)
    counts = np.bincount(idx, minlength=n_sec)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(counts > 0, sums / np.maximum(counts, 1), np.nan)
    centres = (np.arange(n_sec) + 0.5) * width
    return centres, mean


def fourier_anisotropy(centres_rad: np.ndarray, values: np.ndarray) -> tuple[float, float, float]:
    """Least-squares fit of f(θ) = f0·[1 + a·cos 2(θ − θa)] to a rose.

    Returns f0 [units of values], a ≥ 0 [-] and θa [rad] in [0, π) (the direction of the
    largest values). NaN sectors are ignored. Linear in (f0, f0·a·cos 2θa, f0·a·sin 2θa).
    """
    t = np.asarray(centres_rad, dtype=float)
    f = np.asarray(values, dtype=float)
    ok = np.isfinite(f)
    if np.count_nonzero(ok) < 3:
        raise ValueError("a Fourier fit needs at least 3 non-empty sectors")
    A = np.column_stack([np.ones(ok.sum()), np.cos(2 * t[ok]), np.sin(2 * t[ok])])
    (f0, p, q), *_ = np.linalg.lstsq(A, f[ok], rcond=None)
    a = float(np.hypot(p, q) / f0) if f0 != 0 else float("nan")
    theta_a = float((0.5 * np.arctan2(q, p)) % np.pi)
    return float(f0), a, theta_a


def contact_forces(snapshot: Snapshot, include_walls: bool = False) -> dict[str, np.ndarray]:
    """Contact normals (C×3 unit), normal force magnitude |fn| [N] and tangential force
    magnitude |ft| [N] of a reader Snapshot; particle–particle contacts only unless
    include_walls (a wall contact has wall ≥ 0 / id_j = −1 and is not part of the fabric of
    the packing). Empty arrays for a snapshot without contacts."""
    c = snapshot.contacts
    if not c or "normal" not in c:
        return {"normal": np.zeros((0, 3)), "fn": np.zeros(0), "ft": np.zeros(0)}
    keep = np.ones(len(c["fn"]), dtype=bool) if include_walls else (np.asarray(c["wall"]) < 0)
    return {"normal": np.asarray(c["normal"], dtype=float)[keep],
            "fn": np.abs(np.asarray(c["fn"], dtype=float)[keep]),
            "ft": np.linalg.norm(np.asarray(c["ft"], dtype=float)[keep].reshape(-1, 3), axis=1)}


def original_contacts(snapshot: Snapshot) -> np.ndarray:
    """Mask over contact_forces(snapshot)'s contacts: both particles originals (generation 0).
    All False when the snapshot lacks the ids or generations to tell."""
    c, p = snapshot.contacts, snapshot.particles
    if not c or "id_i" not in c or "generation" not in (p or {}):
        return np.zeros(len(contact_forces(snapshot)["fn"]), dtype=bool)
    keep = np.asarray(c["wall"]) < 0
    ids = np.asarray(p["id"])
    gen = np.asarray(p["generation"])
    order = np.argsort(ids)
    def generation_of(x):
        k = np.clip(np.searchsorted(ids, x, sorter=order), 0, len(ids) - 1)
        found = ids[order[k]] == x
        return np.where(found, gen[order[k]], -1)
    gi = generation_of(np.asarray(c["id_i"])[keep])
    gj = generation_of(np.asarray(c["id_j"])[keep])
    return (gi == 0) & (gj == 0)
