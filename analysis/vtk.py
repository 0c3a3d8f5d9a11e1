"""Particle snapshots of a shear result as VTK PolyData XML (.vtp), for ParaView.

    /usr/bin/python3 -m analysis.vtk RESULT.h5 --out-dir DIR

writes DIR/<stem>_snapshotNNN.vtp for every snapshot and DIR/<stem>_final.vtp for the final
state (<stem> = the result's file name without .h5), each atomically (temporary name, then
rename). One point per particle (a vertex cell each, so ParaView shows them as they are;
use the Glyph filter with a sphere scaled by `radius` to see spheres), coordinates in m,
point data `radius` [m], `id`, `generation` and `parent` (−1 for an original particle, or
when the result does not store parents). ASCII, no library beyond numpy.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from analysis.atomic import write_text_atomic
from analysis.reader import Snapshot, load_result


def _array(name: str, values: np.ndarray, vtk_type: str, fmt: str, components: int = 1) -> str:
    flat = np.asarray(values).reshape(-1)
    body = " ".join(fmt % v for v in flat)
    comp = f' NumberOfComponents="{components}"' if components > 1 else ""
    label = f' Name="{name}"' if name else ""
    return f'        <DataArray type="{vtk_type}"{label}{comp} format="ascii">{body}</DataArray>\n'


def polydata(particles: dict, comment: str = "") -> str:
    """The .vtp text of one particle set (reader Snapshot.particles)."""
    x = np.asarray(particles["x"], float).reshape(-1, 3)
    n = len(x)
    pid = np.asarray(particles["id"], np.int64)
    parent = np.asarray(particles["parent"], np.int64) if "parent" in particles else np.full(n, -1, np.int64)
    gen = np.asarray(particles.get("generation", np.zeros(n)), np.int64)
    r = np.asarray(particles["r"], float)
    note = f"<!-- {comment.replace('--', '- -')} -->\n" if comment else ""
    return (
        '<?xml version="1.0"?>\n' + note +
        '<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt64">\n'
        '  <PolyData>\n'
        f'    <Piece NumberOfPoints="{n}" NumberOfVerts="{n}" NumberOfLines="0" NumberOfStrips="0" '
        'NumberOfPolys="0">\n'
        '      <PointData Scalars="radius">\n'
        + _array("radius", r, "Float64", "%.9g")
        + _array("id", pid, "Int64", "%d")
        + _array("generation", gen, "Int32", "%d")
        + _array("parent", parent, "Int64", "%d")
        + '      </PointData>\n'
        '      <Points>\n'
        + _array("", x, "Float64", "%.9g", components=3)
        + '      </Points>\n'
        '      <Verts>\n'
        + _array("connectivity", np.arange(n), "Int64", "%d")
        + _array("offsets", np.arange(1, n + 1), "Int64", "%d")
        + '      </Verts>\n'
        '    </Piece>\n'
        '  </PolyData>\n'
        '</VTKFile>\n'
    )


def export(result: Path, out_dir: Path) -> list[Path]:
    res = load_result(result)
    out_dir.mkdir(parents=True, exist_ok=True)
    stem = Path(result).name.removesuffix(".h5")
    items: list[tuple[str, Snapshot]] = [(f"snapshot{i:03d}", s) for i, s in enumerate(res.snapshots)]
    items.append(("final", res.final))
    written = []
    for tag, snap in items:
        path = out_dir / f"{stem}_{tag}.vtp"
        comment = (f"crushbox {Path(result).name}, {tag}, step {snap.step}, "
                   f"shear displacement {snap.shear_displacement * 1e3:.3f} mm")
        write_text_atomic(path, polydata(snap.particles, comment), encoding="ascii", errors="xmlcharrefreplace")
        written.append(path)
    return written


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Export the particle snapshots of a shear result to VTK (.vtp).")
    ap.add_argument("result", type=Path, help="RESULT.h5 of `crushbox shear`")
    ap.add_argument("--out-dir", required=True, type=Path, help="directory for the .vtp files")
    a = ap.parse_args(argv)
    try:
        paths = export(a.result, a.out_dir)
    except (OSError, ValueError, KeyError) as e:
        print(f"analysis.vtk: {a.result}: {e}", file=sys.stderr)
        return 2
    for p in paths:
        print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
