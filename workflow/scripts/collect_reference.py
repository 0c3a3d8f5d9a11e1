#!/usr/bin/python3
"""Collect a profile's finished results as committed reference data (docs/reference_data.md).

    collect_reference.py --results results/<profile> --out data/reference/<profile> [--build-dir build]

Writes, from the workflow's outputs (the manifest, the per-run summaries, the claims):

    <out>/manifest.json, claims.json, claims.md        copies
    <out>/runs/<run>/summary.json                       the run's summary (analysis/summarise.py)
    <out>/runs/<run>/digest.json                        its content digest (analysis/digest.py),
                                                        with where it came from

one runs/<run>/ per simulation of the manifest (aliases share their run's files). No HDF5
file is copied. The whole folder is built beside <out> and renamed onto it, so a failure
leaves the previous collection as it was. Bad input (no manifest, a missing result or
summary): one line naming the file on stderr, exit status 2, nothing written.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
from pathlib import Path

import refdata
import wfio  # noqa: F401  (imported for its effect: the repository on sys.path, for analysis/)
from analysis import digest  # noqa: E402


class Bad(Exception):
    pass


def _need(path: Path) -> Path:
    if not path.is_file():
        raise Bad(f"{path}: missing")
    return path


def run_record(entry: dict, results: Path, base: Path, meta: dict) -> dict:
    """digest.json of one run: the content record with a `run` section in front of its items."""
    result = _need(base / entry["result"])
    try:
        rec = digest.record(result)
        prov = refdata.result_provenance(result)
    except (digest.DigestError, OSError, KeyError) as e:
        raise Bad(f"{result}: {e}") from None
    run = {"profile": meta["profile"], "name": entry["name"], "kind": entry["kind"], "seed": entry["seed"],
           "state": entry["state"],
           "config_digest": refdata.config_file_digest(_need(results / "configs" / f"{entry['name']}.yaml")),
           "state_config_digest": refdata.config_file_digest(_need(results / "configs" / f"{entry['state']}.yaml")),
           **prov, "analysis_commit": meta["analysis"]["commit"], "analysis_dirty": meta["analysis"]["dirty"],
           "machine": meta["machine"]["model_name"], "cpu": meta["machine"], "build": meta["build"]}
    if meta["build"] is not None and meta["build"]["engine_commit"] != prov["engine_commit"]:
        # the build folder was rebuilt since this run: its flags may not be the ones that ran it
        run["build"] = None
        meta.setdefault("build_mismatch", []).append(entry["name"])
    out = {k: rec[k] for k in ("format", "format_version", "digest")}
    out["run"] = run
    out.update({k: rec[k] for k in ("excluded", "items")})
    return out


def collect(results: Path, out: Path, build_dir: Path | None) -> dict:
    manifest_path = _need(results / "manifest.json")
    try:
        manifest = json.loads(manifest_path.read_text(encoding="utf-8"))
        runs = [e for e in manifest["runs"] if e.get("alias_of") is None]
        profile = manifest["profile"]
    except (ValueError, KeyError, TypeError) as e:
        raise Bad(f"{manifest_path}: not a workflow manifest ({e})") from None
    # manifest paths are relative to the folder the workflow ran in (results/<profile>/..)
    base = results.resolve().parents[1]
    for name in ("claims.json", "claims.md"):
        _need(results / name)
    meta = {"profile": profile, "analysis": refdata.git_head(), "machine": refdata.machine(),
            "build": None if build_dir is None else refdata.build_info(build_dir)}
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.parent / f".{out.name}.tmp-{os.getpid()}"
    old = out.parent / f".{out.name}.old-{os.getpid()}"
    shutil.rmtree(tmp, ignore_errors=True)
    try:
        tmp.mkdir()
        for name in ("manifest.json", "claims.json", "claims.md"):
            shutil.copyfile(results / name, tmp / name)
        for e in runs:
            d = tmp / "runs" / e["name"]
            d.mkdir(parents=True)
            shutil.copyfile(_need(base / e["summary"]), d / "summary.json")
            digest.write_record(run_record(e, results, base, meta), d / "digest.json")
        if out.exists():
            os.rename(out, old)
        try:
            os.rename(tmp, out)
        except OSError:
            if old.exists():
                os.rename(old, out)
            raise
        shutil.rmtree(old, ignore_errors=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return {"runs": len(runs), "meta": meta}


def size(path: Path) -> int:
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", required=True, type=Path, help="results/<profile> of a finished workflow run")
    ap.add_argument("--out", required=True, type=Path, help="data/reference/<profile>")
    ap.add_argument("--build-dir", type=Path, default=None,
                    help="the CMake build folder whose engine made the results (its flags are recorded)")
    a = ap.parse_args(argv)
    try:
        if a.out.resolve().is_relative_to(a.results.resolve()):
            raise Bad(f"{a.out}: inside the results folder {a.results}")
        done = collect(a.results, a.out, a.build_dir)
    except Bad as e:
        print(f"collect_reference: {e}", file=sys.stderr)
        return 2
    for name in done["meta"].get("build_mismatch", []):
        print(f"collect_reference: {name}: the engine in {a.build_dir} was built from another commit than the "
              "run's: its build is not recorded", file=sys.stderr)
    kb = sorted(p.stat().st_size / 1e3 for p in (a.out / "runs").glob("*/summary.json"))
    print(f"collect_reference: {done['runs']} runs -> {a.out} ({size(a.out) / 1e6:.2f} MB"
          + (f"; summaries {kb[0]:.0f}-{kb[-1]:.0f} kB each)" if kb else ")"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
