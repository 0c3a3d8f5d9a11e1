"""Content digest of an HDF5 file: SHA-256 over what the file computed, not over who ran it.

    /usr/bin/python3 -m analysis.digest FILE.h5                   print the digest (64 hex digits)
    /usr/bin/python3 -m analysis.digest FILE.h5 --record OUT.json  and write the per-item record
    /usr/bin/python3 -m analysis.digest diff A B [--all]          first item that differs, and by how much

A and B of `diff` are each an HDF5 file or a record (JSON, written by --record or kept as
data/reference/<profile>/runs/<run>/digest.json). Exit status: 0 identical, 1 different,
2 bad input (a missing or unreadable file, a record of another format), nothing written.

Canonical form (docs/reference_data.md):
- Items are every group (the root included), dataset and attribute of the file, except
  EXCLUDED below (provenance: build and wall-clock information). Storage is not content:
  chunking, compression, the file's free space and object creation order are left out.
- Order: objects by path compared component by component (names by their UTF-8 bytes), an
  object before its attributes, attributes by name. That is a depth-first walk with sorted
  children, a group's attributes before its members.
- An item is hashed as length-prefixed fields (u64 little-endian length, then the bytes):
  path, attribute name ("" for an object), kind (group, dataset, attribute, softlink,
  extlink, datatype), dtype, shape, data. dtype is numpy's type string made little-endian
  ("<f8", "<i8", "<i4", "|u1", "|b1"), "S<n>:<encoding>" for fixed-length strings (their
  bytes as stored, padding included), "vstr:<encoding>" for variable-length strings (each
  element UTF-8 with its own length prefix), "compound:<JSON of the little-endian
  descr>"; shape is the dimensions joined by "," in parentheses ("()" a scalar, "null" an
  empty dataspace, "-" a group); data is the raw values, little-endian, in C order.
- An item's digest is SHA-256 of that encoding; the file's digest is SHA-256 of
  b"crushbox-content-digest-v1\\n" followed by the 32-byte digests of every item in order.
  So a record (every item's path, kind, dtype, shape and digest) reproduces the file's
  digest without the file and can say which item differs.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import struct
import sys
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from analysis.atomic import write_text_atomic

RECORD_FORMAT = "crushbox.content_digest"
RECORD_VERSION = 1
FILE_PREFIX = b"crushbox-content-digest-v1\n"

# What the engine writes about the run rather than its results (engine/src/crushbox/io/:
# shear_state.cpp write_header, write_provenance; scene.cpp), left out so that a rerun by
# another binary, machine, thread count or day gives the same digest. (object path,
# attribute name or None for the object and everything under it): why.
EXCLUDED: dict[tuple[str, str | None], str] = {
    ("/provenance", None): "the run's wall-clock start and end (start_utc, end_utc; a scene's created_utc), "
                           "its command line (paths), thread count, and copies of the build's commit and "
                           "version and of the root's config and seed: what ran it, not what it computed "
                           "(exactly the group --no-provenance leaves out)",
    ("/", "crushbox_git_commit"): "the commit the binary was built from (with -dirty): a rerun by another "
                                  "commit that computes the same numbers is the same content",
    ("/", "crushbox_version"): "the engine's version string: build information, like the commit",
}


class DigestError(ValueError):
    """Bad input: a file that is not HDF5, a record of another format, a type with no
    canonical form. The message names the file (and the item)."""


@dataclass
class Item:
    path: str            # object path ("/", "/series/step")
    attr: str | None     # attribute name, None for the object itself
    kind: str
    dtype: str
    shape: tuple | None  # None: empty dataspace or a group
    sha256: str

    @property
    def name(self) -> str:
        """How an item is named in messages: PATH, or PATH@ATTR for an attribute."""
        return self.path if self.attr is None else f"{self.path}@{self.attr}"

    def key(self) -> tuple:
        return sort_key(self.path, self.attr)

    def as_json(self) -> dict:
        return {"path": self.path, "attr": self.attr, "kind": self.kind, "dtype": self.dtype,
                "shape": None if self.shape is None else list(self.shape), "sha256": self.sha256}


def sort_key(path: str, attr: str | None) -> tuple:
    """The canonical order: path components, the object before its attributes, attributes by name."""
    comps = tuple(c.encode("utf-8") for c in path.split("/") if c)
    return (comps, 0, b"") if attr is None else (comps, 1, attr.encode("utf-8"))


def _excluded(path: str, attr: str | None) -> bool:
    for (p, a) in EXCLUDED:
        if a is None and (path == p or path.startswith(p.rstrip("/") + "/")):
            return True
        if a is not None and attr == a and path == p:
            return True
    return False


def _field(b: bytes) -> bytes:
    return struct.pack("<Q", len(b)) + b


def _shape_text(shape: tuple | None, kind: str) -> str:
    if kind in ("group", "softlink", "extlink", "datatype"):
        return "-"
    if shape is None:
        return "null"
    return "(" + ",".join(str(int(n)) for n in shape) + ")"


def canonical(dt: np.dtype, where: str) -> tuple[str, np.dtype | None]:
    """(canonical dtype text, little-endian numpy dtype to convert to; None for vlen strings)."""
    s = h5py.check_string_dtype(dt)
    if s is not None:
        if s.length is None:
            return f"vstr:{s.encoding}", None
        return f"S{s.length}:{s.encoding}", dt
    if dt.names is not None and not dt.hasobject:
        le = dt.newbyteorder("<")
        return "compound:" + json.dumps(le.descr), le
    if dt.hasobject or h5py.check_vlen_dtype(dt) is not None or h5py.check_ref_dtype(dt) is not None:
        raise DigestError(f"{where}: type {dt} has no canonical form here (references and variable-length "
                          "sequences are not digested)")
    if dt.kind in "biufc":
        le = dt.newbyteorder("<")
        return le.str, le
    if dt.kind == "S":  # bytes without h5py's string marker
        return f"S{dt.itemsize}:ascii", dt
    raise DigestError(f"{where}: type {dt} has no canonical form here")


def _data_bytes(arr, dt: np.dtype, le: np.dtype | None) -> bytes:
    if le is None:  # variable-length strings: each element as UTF-8 with its length
        flat = np.asarray(arr, dtype=object).reshape(-1)
        out = []
        for v in flat:
            b = v.encode("utf-8") if isinstance(v, str) else bytes(v)
            out.append(_field(b))
        return b"".join(out)
    return np.ascontiguousarray(np.asarray(arr, dtype=dt).astype(le, copy=False)).tobytes()


def _hash(path: str, attr: str | None, kind: str, dtype: str, shape: tuple | None, data: bytes) -> str:
    h = hashlib.sha256()
    for f in (path, attr or "", kind, dtype, _shape_text(shape, kind)):
        h.update(_field(f.encode("utf-8")))
    h.update(_field(data))
    return h.hexdigest()


def read_attr(obj, name: str, where: str):
    """(dtype text, shape, numpy value or None, raw bytes) of one attribute, as stored."""
    aid = obj.attrs.get_id(name)
    dt = aid.dtype
    text, le = canonical(dt, where)
    if aid.get_space().get_simple_extent_type() == h5py.h5s.NULL:
        return text, None, None, b""
    shape = tuple(aid.shape)
    if le is None:
        v = obj.attrs[name]
        return text, shape, v, _data_bytes(v, dt, le)
    arr = np.empty(shape, dtype=dt)
    aid.read(arr)
    return text, shape, arr, _data_bytes(arr, dt, le)


def read_dataset(ds, where: str):
    """(dtype text, shape, numpy value or None, raw bytes) of one dataset, as stored."""
    dt = ds.dtype
    text, le = canonical(dt, where)
    if ds.shape is None:
        return text, None, None, b""
    shape = tuple(ds.shape)
    if le is None:
        v = ds[()]
        return text, shape, v, _data_bytes(v, dt, le)
    arr = np.empty(shape, dtype=dt)
    if arr.size:
        ds.read_direct(arr)
    return text, shape, arr, _data_bytes(arr, dt, le)


def _attrs(obj, path: str, out: list[Item]) -> None:
    for name in sorted(obj.attrs.keys()):
        if _excluded(path, name):
            continue
        where = f"{path}@{name}"
        try:
            text, shape, _, data = read_attr(obj, name, where)
        except OSError as e:
            raise DigestError(f"{where}: unreadable ({e})") from None
        out.append(Item(path, name, "attribute", text, shape, _hash(path, name, "attribute", text, shape, data)))


def _walk(group: h5py.Group, path: str, out: list[Item]) -> None:
    out.append(Item(path, None, "group", "-", None, _hash(path, None, "group", "-", None, b"")))
    _attrs(group, path, out)
    for name in sorted(group.keys()):
        child = path.rstrip("/") + "/" + name
        if _excluded(child, None):
            continue
        link = group.get(name, getlink=True)
        if isinstance(link, h5py.SoftLink):  # not followed: the link itself is the content
            out.append(Item(child, None, "softlink", "-", None,
                            _hash(child, None, "softlink", "-", None, link.path.encode("utf-8"))))
            continue
        if isinstance(link, h5py.ExternalLink):
            data = link.filename.encode("utf-8") + b"\0" + link.path.encode("utf-8")
            out.append(Item(child, None, "extlink", "-", None, _hash(child, None, "extlink", "-", None, data)))
            continue
        obj = group[name]
        if isinstance(obj, h5py.Group):
            _walk(obj, child, out)
        elif isinstance(obj, h5py.Dataset):
            try:
                text, shape, _, data = read_dataset(obj, child)
            except OSError as e:  # a damaged chunk: name the dataset, not a traceback
                raise DigestError(f"{child}: unreadable ({e})") from None
            out.append(Item(child, None, "dataset", text, shape, _hash(child, None, "dataset", text, shape, data)))
            _attrs(obj, child, out)
        else:  # a named datatype
            text, _ = canonical(obj.dtype, child)
            out.append(Item(child, None, "datatype", text, None,
                            _hash(child, None, "datatype", text, None, text.encode("utf-8"))))
            _attrs(obj, child, out)


def _open(path: str | Path) -> h5py.File:
    try:
        return h5py.File(path, "r")
    except FileNotFoundError:
        raise DigestError(f"{path}: no such file") from None
    except OSError as e:
        raise DigestError(f"{path}: not a readable HDF5 file ({e})") from None


def items(path: str | Path) -> list[Item]:
    """Every item of the file in canonical order."""
    with _open(path) as f:
        out: list[Item] = []
        try:
            _walk(f, "/", out)
        except DigestError as e:
            raise DigestError(f"{path}: {e}") from None
    out.sort(key=Item.key)
    return out


def file_digest(its: list[Item]) -> str:
    h = hashlib.sha256(FILE_PREFIX)
    for it in sorted(its, key=Item.key):
        h.update(bytes.fromhex(it.sha256))
    return h.hexdigest()


def digest(path: str | Path) -> str:
    """The content digest of an HDF5 file (64 hex digits)."""
    return file_digest(items(path))


def record(path: str | Path) -> dict:
    """The per-item record of a file: its digest, the exclusions and every item."""
    its = items(path)
    return {"format": RECORD_FORMAT, "format_version": RECORD_VERSION, "digest": file_digest(its),
            "excluded": [{"path": p, "attr": a, "why": why} for (p, a), why in EXCLUDED.items()],
            "items": [it.as_json() for it in its]}


def record_text(rec: dict) -> str:
    """JSON with one line per item: small, and a changed item is a one-line diff in git."""
    head = {k: v for k, v in rec.items() if k != "items"}
    lines = json.dumps(head, indent=1, allow_nan=False)[:-2]  # without the closing "\n}"
    body = ",\n  ".join(json.dumps(i, allow_nan=False) for i in rec["items"])
    return lines + ',\n "items": [\n  ' + body + "\n ]\n}\n"


def write_record(rec: dict, path: str | Path) -> None:
    write_text_atomic(path, record_text(rec))


def load_record(path: str | Path) -> tuple[dict, list[Item]]:
    """A record's JSON and its items; DigestError naming the file and key when it is not one."""
    try:
        rec = json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DigestError(f"{path}: no such file") from None
    except (OSError, ValueError) as e:
        raise DigestError(f"{path}: not a JSON record ({e})") from None
    if not isinstance(rec, dict) or rec.get("format") != RECORD_FORMAT:
        found = rec.get("format") if isinstance(rec, dict) else rec
        raise DigestError(f"{path}: format: expected {RECORD_FORMAT!r}, found {found!r}")
    if rec.get("format_version") != RECORD_VERSION:
        raise DigestError(f"{path}: format_version: expected {RECORD_VERSION}, found {rec.get('format_version')!r}")
    try:
        its = [Item(i["path"], i["attr"], i["kind"], i["dtype"], None if i["shape"] is None else tuple(i["shape"]),
                    i["sha256"]) for i in rec["items"]]
        stated = rec["digest"]
    except (KeyError, TypeError) as e:
        raise DigestError(f"{path}: items: an entry lacks {e}") from None
    # the digest must follow from the items (a hand-edited record would compare wrongly)
    if file_digest(its) != stated:
        raise DigestError(f"{path}: digest: {stated} does not follow from its items ({file_digest(its)})")
    return rec, its


def load(path: str | Path) -> tuple[str, list[Item]]:
    """An HDF5 file or a record: (its digest, its items)."""
    p = Path(path)
    if p.suffix == ".json":
        rec, its = load_record(p)
        return rec["digest"], its
    its = items(p)
    return file_digest(its), its


# -- differences -----------------------------------------------------------------------


def _read_value(path: str | Path, it: Item):
    with _open(path) as f:
        obj = f[it.path]
        if it.attr is None:
            return read_dataset(obj, it.name)[2]
        return read_attr(obj, it.attr, it.name)[2]


def _text(v) -> str | None:
    if isinstance(v, np.ndarray) and v.shape == () and v.dtype.kind in "SO":
        v = v[()]
    if isinstance(v, bytes):
        return v.rstrip(b"\0").decode("utf-8", "replace")
    return v if isinstance(v, str) else None


def _json_first_difference(a, b, where: str = "") -> str | None:
    """The first key path at which two JSON values differ (configs are JSON attributes)."""
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            sub = f"{where}.{k}" if where else k
            if k not in a or k not in b:
                return f"key {sub}: only in {'B' if k not in a else 'A'}"
            d = _json_first_difference(a[k], b[k], sub)
            if d:
                return d
        return None
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b)):
            d = _json_first_difference(x, y, f"{where}[{i}]")
            if d:
                return d
        return None
    return None if a == b else f"key {where or '(top)'}: {json.dumps(a)} vs {json.dumps(b)}"


def _clip(s: str, n: int = 60) -> str:
    return s if len(s) <= n else s[:n] + "..."


def amount(a, b) -> str:
    """How two values of one item differ: element counts and the largest difference."""
    ta, tb = _text(a), _text(b)
    if ta is not None and tb is not None:
        try:
            d = _json_first_difference(json.loads(ta), json.loads(tb))
            if d:
                return f"JSON {d}"
        except ValueError:
            pass
        i = next((k for k, (x, y) in enumerate(zip(ta, tb)) if x != y), min(len(ta), len(tb)))
        return f"text differs from character {i}: {_clip(ta[i:])!r} vs {_clip(tb[i:])!r}"
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape:
        rows = f"; {a.shape[0]} vs {b.shape[0]} rows" if a.ndim and b.ndim else ""
        return f"shape {a.shape} vs {b.shape}{rows}"
    if a.dtype.kind not in "biuf" or b.dtype.kind not in "biuf":
        diff = a != b
        return f"{int(np.count_nonzero(diff))} of {a.size} elements differ"
    same = a == b
    if a.dtype.kind == "f" or b.dtype.kind == "f":
        same |= np.isnan(a.astype(float)) & np.isnan(b.astype(float))
    n = int(np.count_nonzero(~same))
    if n == 0:
        return "values equal (the bytes differ: signed zeros or NaN payloads)"
    if a.dtype.kind == "b":
        return f"{n} of {a.size} elements differ"
    if a.ndim == 0:
        return f"{a[()]!r} vs {b[()]!r} (|A - B| = {abs(float(a) - float(b)):.6g})"
    da = np.atleast_1d(np.abs(a.astype(np.float64) - b.astype(np.float64)))
    da[np.atleast_1d(same)] = 0.0
    first = tuple(int(i) for i in np.argwhere(~same)[0]) if a.ndim else ()
    return (f"{n} of {a.size} elements differ, max |A - B| = {np.nanmax(da):.6g}"
            f" (first at {list(first)}: {a[first]!r} vs {b[first]!r})")


def _is_text(it: Item) -> bool:
    # a fixed-length string's dtype carries its length: another text is another dtype
    return it.dtype.startswith(("S", "vstr:"))


@dataclass
class Difference:
    item: Item | None   # the item in A (None: only in B)
    other: Item | None  # the item in B (None: only in A)
    detail: str

    @property
    def name(self) -> str:
        return (self.item or self.other).name

    def line(self) -> str:
        it = self.item or self.other
        what = f"{it.kind} {it.dtype} {'' if it.shape is None else tuple(it.shape)}".rstrip()
        return f"{self.name} ({what}): {self.detail}"


def differences(a_items: list[Item], b_items: list[Item], a_file=None, b_file=None,
                quantify: int = 1) -> list[Difference]:
    """Every item that differs, in canonical order; the first `quantify` of them with the
    amount when both files are HDF5 (a_file, b_file), else what the records can say."""
    amap = {(i.path, i.attr): i for i in a_items}
    bmap = {(i.path, i.attr): i for i in b_items}
    keys = sorted(set(amap) | set(bmap), key=lambda k: sort_key(*k))
    out: list[Difference] = []
    for k in keys:
        x, y = amap.get(k), bmap.get(k)
        if x is not None and y is not None and x.sha256 == y.sha256:
            continue
        if x is None or y is None:
            out.append(Difference(x, y, f"only in {'A' if y is None else 'B'}"))
        elif (x.kind, x.dtype) != (y.kind, y.dtype) and not (x.kind == y.kind and _is_text(x) and _is_text(y)):
            out.append(Difference(x, y, f"{x.kind} {x.dtype} vs {y.kind} {y.dtype}"))
        elif x.shape != y.shape:
            rows = f"; {x.shape[0]} vs {y.shape[0]} rows" if x.shape and y.shape else ""
            out.append(Difference(x, y, f"shape {x.shape} vs {y.shape}{rows}"))
        elif a_file is not None and b_file is not None and len(out) < quantify and x.kind != "group":
            out.append(Difference(x, y, amount(_read_value(a_file, x), _read_value(b_file, y))))
        else:
            same = "content differs, same type and shape" if x.dtype == y.dtype else \
                f"text differs ({x.dtype} vs {y.dtype})"
            out.append(Difference(x, y, same + ("" if a_file is not None and b_file is not None else
                                                " (a record holds digests, not values: diff two HDF5 files "
                                                "for the amount)")))
    return out


def compare(a: str | Path, b: str | Path, show_all: bool = False) -> tuple[int, str]:
    """(exit status, report) of `diff A B`: 0 identical, 1 different."""
    da, ia = load(a)
    db, ib = load(b)
    if da == db:
        return 0, f"identical (digest {da})"
    h5a = None if Path(a).suffix == ".json" else a
    h5b = None if Path(b).suffix == ".json" else b
    diffs = differences(ia, ib, h5a, h5b, quantify=len(ia) + len(ib) if show_all else 1)
    lines = [f"differs: {diffs[0].line()}" if diffs else "differs: the digests differ but no item does"]
    if show_all:
        lines += [f"  {d.line()}" for d in diffs[1:]]
    lines.append(f"{len(diffs)} of {len(set((i.path, i.attr) for i in ia + ib))} items differ "
                 f"(A: {a}, digest {da[:16]}; B: {b}, digest {db[:16]})")
    return 1, "\n".join(lines)


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        if argv[:1] == ["diff"]:
            ap = argparse.ArgumentParser(prog="python3 -m analysis.digest diff",
                                         description="The first item in which A and B differ, and by how much.")
            ap.add_argument("a", help="FILE.h5 or a record (.json)")
            ap.add_argument("b", help="FILE.h5 or a record (.json)")
            ap.add_argument("--all", action="store_true", help="list every item that differs")
            o = ap.parse_args(argv[1:])
            status, text = compare(o.a, o.b, o.all)
            print(text)
            return status
        ap = argparse.ArgumentParser(prog="python3 -m analysis.digest", description=__doc__.splitlines()[0])
        ap.add_argument("file", help="an HDF5 file")
        ap.add_argument("--record", metavar="OUT.json", help="also write the per-item record (atomically)")
        o = ap.parse_args(argv)
        rec = record(o.file)
        if o.record:
            write_record(rec, o.record)
        print(rec["digest"])
        return 0
    except DigestError as e:
        print(f"digest: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
