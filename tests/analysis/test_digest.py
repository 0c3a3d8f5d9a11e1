"""analysis.digest on small files written with h5py in the engine's layout (docs/shear.md):
what the content digest includes, what it leaves out, and what `diff` names."""
from __future__ import annotations

import json

import h5py
import numpy as np
import pytest

from analysis import digest


def write(path, *, commit="91c96b6bd2a1", start="2026-12-25T10:00:00Z", end="2026-12-25T10:02:00Z",
          threads=1, reverse=False, height=None, rows=5, big_endian=False, chunked=False, track_order=False):
    """A result-like file; `reverse` creates every group, dataset and attribute in the opposite order."""
    h = np.linspace(0.024, 0.0238, rows) if height is None else height
    step = np.arange(rows, dtype=">i8" if big_endian else "<i8")
    root_attrs = [("format", np.bytes_("crushbox.shear_result")), ("format_version", np.int64(1)),
                  ("crushbox_version", np.bytes_("0.1.0")), ("crushbox_git_commit", np.bytes_(commit)),
                  ("config", np.bytes_(json.dumps({"seed": 1, "shear": {"velocity_mm_s": 1000.0}}))),
                  ("seed", np.int64(1))]
    series = [("step", step), ("height", h), ("crush_events", np.zeros((rows, 4), dtype=np.int64))]
    prov = [("command_line", np.bytes_(f"crushbox shear /tmp/x{threads}/run.yaml --threads {threads}")),
            ("start_utc", np.bytes_(start)), ("end_utc", np.bytes_(end)), ("threads", np.int64(threads)),
            ("crushbox_git_commit", np.bytes_(commit))]
    order = (lambda xs: list(reversed(xs))) if reverse else list
    with h5py.File(path, "w", track_order=track_order) as f:
        def body():
            g = f.create_group("series", track_order=track_order)
            for name, v in order(series):
                if chunked and v.ndim:
                    g.create_dataset(name, data=v, chunks=True, compression="gzip")
                else:
                    g[name] = v
            g.attrs["rows"] = np.int64(rows)
            g.attrs["columns"] = np.int64(len(series))
        if not reverse:
            body()
        for k, v in order(root_attrs):
            f.attrs[k] = v
        if reverse:
            body()
        p = f.create_group("provenance")
        for k, v in order(prov):
            p.attrs[k] = v
    return path


def test_provenance_and_timestamps_do_not_count(tmp_path):
    a = write(tmp_path / "a.h5")
    b = write(tmp_path / "b.h5", commit="0123456789ab-dirty", start="2027-01-01T00:00:00Z",
              end="2027-01-01T05:00:00Z", threads=2)
    assert digest.digest(a) == digest.digest(b)
    assert digest.compare(a, b)[0] == 0
    names = {it.name for it in digest.items(a)}
    assert "/@crushbox_git_commit" not in names and "/@crushbox_version" not in names
    assert not any(n.startswith("/provenance") for n in names)
    assert {"/@config", "/@seed", "/series/height", "/series@rows"} <= names


def test_a_changed_byte_changes_the_digest_and_diff_names_the_dataset(tmp_path, capsys):
    a = write(tmp_path / "a.h5")
    h = np.linspace(0.024, 0.0238, 5)
    # one bit of one value: the smallest change a float can have
    h[3] = np.frombuffer((np.frombuffer(h[3].tobytes(), dtype="<u8") ^ 1).tobytes(), dtype="<f8")[0]
    b = write(tmp_path / "b.h5", height=h)
    assert digest.digest(a) != digest.digest(b)
    status, text = digest.compare(a, b)
    assert status == 1
    first = text.splitlines()[0]
    assert first.startswith("differs: /series/height (dataset <f8 (5,)): 1 of 5 elements differ")
    assert "first at [3]" in first
    assert "1 of " in text.splitlines()[-1]
    # the command line: same report, exit status 1
    assert digest.main(["diff", str(a), str(b)]) == 1
    assert "/series/height" in capsys.readouterr().out


def test_order_of_creation_and_storage_do_not_count(tmp_path):
    a = write(tmp_path / "a.h5")
    for i, kw in enumerate([{"reverse": True}, {"reverse": True, "track_order": True}, {"chunked": True},
                            {"big_endian": True}]):
        b = write(tmp_path / f"b{i}.h5", **kw)
        assert digest.digest(b) == digest.digest(a), kw
    with h5py.File(tmp_path / "b1.h5") as f:  # the attributes really are in another order there
        assert list(f.attrs) == ["seed", "config", "crushbox_git_commit", "crushbox_version", "format_version",
                                 "format"]


def test_shapes_types_and_missing_items_are_named(tmp_path):
    a = write(tmp_path / "a.h5")
    b = write(tmp_path / "b.h5", rows=7)
    status, text = digest.compare(a, b)
    assert status == 1
    # canonical order: root attributes first, then /series, its attributes, its datasets
    assert text.splitlines()[0] == "differs: /series@rows (attribute <i8 ()): 5 vs 7 (|A - B| = 2)"
    d = digest.differences(digest.items(a), digest.items(b), a, b, quantify=0)
    assert [x.name for x in d] == ["/series@rows", "/series/crush_events", "/series/height", "/series/step"]
    assert d[1].detail == "shape (5, 4) vs (7, 4); 5 vs 7 rows"
    with h5py.File(b, "a") as f:
        f["extra"] = np.zeros(2, dtype=np.int32)
        f.attrs["seed"] = np.int32(1)        # same value, another type: not the same content
    d = digest.differences(digest.items(a), digest.items(b))
    assert "/@seed" in [x.name for x in d] and d[0].detail == "attribute <i8 vs attribute <i4"
    assert any(x.name == "/extra" and x.detail == "only in B" for x in d)


def test_config_attribute_differences_name_the_key(tmp_path):
    a = write(tmp_path / "a.h5")
    b = write(tmp_path / "b.h5")
    with h5py.File(b, "a") as f:
        f.attrs["config"] = np.bytes_(json.dumps({"seed": 1, "shear": {"velocity_mm_s": 500.0}}))
    status, text = digest.compare(a, b)
    assert status == 1 and "/@config" in text and "JSON key shear.velocity_mm_s: 1000.0 vs 500.0" in text


def test_record_reproduces_the_digest_and_names_the_item(tmp_path, capsys):
    a = write(tmp_path / "a.h5")
    b = write(tmp_path / "b.h5", height=np.linspace(0.024, 0.0237, 5))
    out = tmp_path / "a.json"
    assert digest.main([str(a), "--record", str(out)]) == 0
    assert capsys.readouterr().out.strip() == digest.digest(a)
    rec, its = digest.load_record(out)
    assert rec["digest"] == digest.digest(a) == digest.file_digest(its)
    assert {(e["path"], e["attr"]) for e in rec["excluded"]} == set(digest.EXCLUDED)
    assert digest.compare(out, a)[0] == 0
    status, text = digest.compare(out, b)
    assert status == 1 and text.startswith("differs: /series/height (dataset <f8 (5,)): content differs")
    # a record whose digest does not follow from its items is refused (exit 2, file and key named)
    rec["items"][-1]["sha256"] = "0" * 64
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(rec))
    with pytest.raises(digest.DigestError, match="bad.json: digest:"):
        digest.load_record(bad)
    assert digest.main(["diff", str(bad), str(a)]) == 2
    assert "bad.json: digest:" in capsys.readouterr().err


def test_bad_input_exits_2_and_writes_nothing(tmp_path, capsys):
    (tmp_path / "not.h5").write_text("plain text")
    out = tmp_path / "rec.json"
    assert digest.main([str(tmp_path / "not.h5"), "--record", str(out)]) == 2
    assert "not.h5: not a readable HDF5 file" in capsys.readouterr().err
    assert not out.exists() and list(tmp_path.iterdir()) == [tmp_path / "not.h5"]
    assert digest.main(["diff", str(tmp_path / "missing.h5"), str(tmp_path / "not.h5")]) == 2
    assert "missing.h5: no such file" in capsys.readouterr().err
    (tmp_path / "other.json").write_text(json.dumps({"format": "crushbox.shear_summary"}))
    assert digest.main(["diff", str(tmp_path / "other.json"), str(tmp_path / "not.h5")]) == 2
    assert "other.json: format: expected 'crushbox.content_digest'" in capsys.readouterr().err
