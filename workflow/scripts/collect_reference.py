#!/usr/bin/python3
"""Collect a profile's finished results as committed reference data (docs/reference_data.md).

    collect_reference.py --results results/<profile> --out data/reference/<profile> [--build-dir build]
    collect_reference.py --partial --results results/<profile> --out data/reference/<profile> [--profile P] [--build-dir build]

Writes, from the workflow's outputs (the manifest, the per-run summaries, the claims):

    <out>/manifest.json, claims.json, claims.md        copies
    <out>/runs/<run>/summary.json                       the run's summary (analysis/summarise.py)
    <out>/runs/<run>/digest.json                        its content digest (analysis/digest.py),
                                                        with where it came from

one runs/<run>/ per simulation of the manifest (aliases share their run's files). No HDF5
file is copied. The whole folder is built beside <out> and renamed onto it, so a failure
leaves the previous collection as it was. Bad input (no manifest, a missing result or
summary): one line naming the file on stderr, exit status 2, nothing written.

--partial (a profile accumulated across sessions, docs/reference_data.md): every run of the
profile's plan with a finished result and summary in <results> is merged into the committed
collection in <out>; a committed run is kept, and one whose new result has another digest, or
any run from another engine, stops it (exit status 2, nothing written). It writes
<out>/status.json (accumulate.py status) and, once every run of the plan is committed, the
manifest from the plan and the committed summaries (make_manifest.manifest_from_data) and the
claims on it. The profile is --profile, else <out>'s folder name.
"""
from __future__ import annotations

import argparse
import base64
import json
import os
import shutil
import sys
import tempfile
from pathlib import Path

import accumulate
import fromdata
import make_manifest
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
    tree, why = refdata.engine_tree(prov["engine_commit"])
    if why:
        meta.setdefault("tree_warnings", {}).setdefault(why, []).append(entry["name"])
    run = {"profile": meta["profile"], "name": entry["name"], "kind": entry["kind"], "seed": entry["seed"],
           "state": entry["state"],
           "config_digest": refdata.config_file_digest(_need(results / "configs" / f"{entry['name']}.yaml")),
           "state_config_digest": refdata.config_file_digest(_need(results / "configs" / f"{entry['state']}.yaml")),
           **prov, "engine_tree": tree,
           "analysis_commit": meta["analysis"]["commit"], "analysis_dirty": meta["analysis"]["dirty"],
           "machine": meta["machine"]["model_name"], "cpu": meta["machine"], "build": meta["build"]}
    if meta["build"] is not None and meta["build"]["engine_commit"] != prov["engine_commit"] \
            and (tree is None or refdata.engine_tree(meta["build"]["engine_commit"])[0] != tree):
        # the build folder was rebuilt from other engine sources since this run: its flags may
        # not be the ones that ran it (a rebuild of the same engine/ tree keeps its configuration)
        run["build"] = None
        meta.setdefault("build_mismatch", []).append(entry["name"])
    out = {k: rec[k] for k in ("format", "format_version", "digest")}
    out["run"] = run
    out.update({k: rec[k] for k in ("excluded", "items")})
    return out


def install(tmp: Path, out: Path) -> None:
    """tmp renamed onto out; the previous out is put back if the rename fails."""
    old = out.parent / f".{out.name}.old-{os.getpid()}"
    if out.exists():
        os.rename(out, old)
    try:
        os.rename(tmp, out)
    except OSError:
        if old.exists():
            os.rename(old, out)
        raise
    shutil.rmtree(old, ignore_errors=True)


def _one_engine(identities: dict[str, dict]) -> None:
    try:
        accumulate.check_one_engine(identities)
    except accumulate.Bad as e:
        raise Bad(str(e)) from None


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
    records = {e["name"]: run_record(e, results, base, meta) for e in runs}
    _one_engine({n: refdata.engine_identity(r["run"]) for n, r in records.items()})
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.parent / f".{out.name}.tmp-{os.getpid()}"
    shutil.rmtree(tmp, ignore_errors=True)
    try:
        tmp.mkdir()
        for name in ("manifest.json", "claims.json", "claims.md"):
            shutil.copyfile(results / name, tmp / name)
        for e in runs:
            d = tmp / "runs" / e["name"]
            d.mkdir(parents=True)
            shutil.copyfile(_need(base / e["summary"]), d / "summary.json")
            digest.write_record(records[e["name"]], d / "digest.json")
        install(tmp, out)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return {"runs": len(runs), "meta": meta}


def marked_incomplete(base: Path, path: str) -> bool:
    """Snakemake's own mark of an output whose job has not finished (.snakemake/incomplete/,
    the path's URL-safe base64: snakemake/persistence.py)."""
    b64 = base64.urlsafe_b64encode(path.encode()).decode()
    return len(b64) < 255 and (base / ".snakemake" / "incomplete" / b64).exists()


def finished(plan, e: dict, results: Path, base: Path) -> str | None:
    """Why a run of the plan with a result and a summary in results/ is not collected, or None."""
    res, summ = base / e["result"], base / e["summary"]
    if marked_incomplete(base, e["result"]) or marked_incomplete(base, e["summary"]):
        return "Snakemake marks it incomplete (a job that did not finish)"
    if summ.stat().st_mtime < res.stat().st_mtime:
        return f"{summ} is older than its result (summarise it again)"
    for name in (e["name"], e["state"]):
        cfg = _need(results / "configs" / f"{name}.yaml")
        if refdata.config_file_digest(cfg) != refdata.config_digest(plan.run_config(name)):
            return f"{cfg} is not the plan's run config now (a result of an older profile: rerun it)"
    return None


def run_claims(man: dict, stage: Path, profile: str) -> None:
    """claims.json and claims.md of the staged collection: the command fromdata.py runs, on the
    staged manifest with each summary at its staged copy, so fromdata reproduces them."""
    with tempfile.TemporaryDirectory(prefix=f"crushbox-claims-{profile}-") as d:
        try:
            m = fromdata.reference_manifest(stage, stage.parent, profile, need_claims=False)
        except fromdata.Bad as e:
            raise Bad(str(e)) from None
        path = Path(d) / "manifest.json"
        path.write_text(json.dumps(m, indent=1) + "\n", encoding="utf-8")
        try:
            fromdata.step([sys.executable, "-m", "analysis.claims", "--manifest", str(path), "--out-dir", d], "claims")
        except fromdata.Failed as e:
            raise Bad(str(e)) from None
        for name in ("claims.json", "claims.md"):
            shutil.copyfile(Path(d) / name, stage / name)


def collect_partial(results: Path, out: Path, build_dir: Path | None, profile: str) -> dict:
    try:
        plan = accumulate.plan_of(profile)
        committed = accumulate.committed_records(out)
    except accumulate.Bad as e:
        raise Bad(str(e)) from None
    base = results.resolve().parents[1]
    meta = {"profile": plan.profile, "analysis": refdata.git_head(), "machine": refdata.machine(),
            "build": None if build_dir is None else refdata.build_info(build_dir)}
    new, skipped = {}, {}
    for e in plan.simulations():
        if not ((base / e["result"]).is_file() and (base / e["summary"]).is_file()):
            continue
        why = finished(plan, e, results, base)
        if why:
            skipped[e["name"]] = why
            continue
        try:
            summary = json.loads((base / e["summary"]).read_text(encoding="utf-8"))
        except (OSError, ValueError) as x:
            raise Bad(f"{base / e['summary']}: not JSON ({x})") from None
        if not isinstance(summary, dict) or summary.get("format") != "crushbox.shear_summary":
            raise Bad(f"{base / e['summary']}: key format: not a run summary (crushbox.shear_summary)")
        new[e["name"]] = run_record(e, results, base, meta)
    _one_engine({**{n: refdata.engine_identity(r["run"]) for n, r in committed.items()},
                 **{n: refdata.engine_identity(r["run"]) for n, r in new.items()}})
    kept, summary_changed = [], []
    for name in [n for n in new if n in committed]:
        old = committed[name]
        if new[name]["digest"] != old["digest"]:
            _, old_items = digest.load_record(out / "runs" / name / "digest.json")
            new_items = digest.items(base / plan.result_path(name))
            diffs = digest.differences(new_items, old_items)
            first = diffs[0].line() if diffs else "the digests differ but no item does"
            stale = accumulate.stale_reason(plan, name, old["run"])
            raise Bad(f"run {name}: the result {base / plan.result_path(name)} differs from the committed "
                      f"{out / 'runs' / name / 'digest.json'}: {first} ({len(diffs)} of {len(old_items)} items differ)"
                      + (f"; the committed run is stale ({stale}): remove {out / 'runs' / name} to collect the new one"
                         if stale else "; the same engine and run config did not reproduce it (build flags, compiler, "
                         "machine: docs/reference_data.md, \"What the digest depends on\")"))
        kept.append(name)
        if (base / plan.summary_path(name)).read_bytes() != (out / "runs" / name / "summary.json").read_bytes():
            summary_changed.append(name)
    added = [n for n in new if n not in committed]
    # a kept run's committed record stays as it is: its warnings are not news
    meta["tree_warnings"] = {why: ns for why, names in meta.get("tree_warnings", {}).items()
                             if (ns := [n for n in names if n in added])}
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.parent / f".{out.name}.tmp-{os.getpid()}"
    shutil.rmtree(tmp, ignore_errors=True)
    wrote_manifest = False
    try:
        if out.is_dir():
            shutil.copytree(out, tmp, symlinks=True)
        else:
            tmp.mkdir()
        for name in added:
            d = tmp / "runs" / name
            d.mkdir(parents=True)
            shutil.copyfile(base / plan.summary_path(name), d / "summary.json")
            digest.write_record(new[name], d / "digest.json")
        st = accumulate.status(plan, tmp, {**committed, **{n: new[n] for n in added}})
        if st["complete"] and (added or not manifest_current(plan, tmp)):
            commit, dirty = make_manifest.repo_state(cwd=refdata.REPO)
            try:
                man = make_manifest.manifest_from_data(plan, tmp, refdata.REPO / "config" / "claims.yaml",
                                                       commit, dirty)
            except ValueError as x:
                raise Bad(str(x)) from None
            (tmp / "manifest.json").write_text(make_manifest.manifest_text(man), encoding="utf-8")
            run_claims(man, tmp, plan.profile)
            wrote_manifest = True
        # fromdata's input: a manifest of this plan's runs, all committed
        st["manifest"] = st["complete"] and manifest_current(plan, tmp)
        (tmp / "status.json").write_text(json.dumps(st, indent=1) + "\n", encoding="utf-8")
        install(tmp, out)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return {"runs": len(added), "added": added, "kept": kept, "skipped": skipped, "summary_changed": summary_changed,
            "status": st, "wrote_manifest": wrote_manifest, "meta": meta}


def manifest_current(plan, ref_dir: Path) -> bool:
    """ref_dir has a manifest of this plan's runs (one written before the plan changed is not)."""
    try:
        man = json.loads((ref_dir / "manifest.json").read_text(encoding="utf-8"))
        return [r["name"] for r in man["runs"]] == [r["name"] for r in plan.manifest_runs()]
    except (OSError, ValueError, KeyError, TypeError):
        return False


def size(path: Path) -> int:
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", required=True, type=Path, help="results/<profile> of a finished workflow run")
    ap.add_argument("--out", required=True, type=Path, help="data/reference/<profile>")
    ap.add_argument("--build-dir", type=Path, default=None,
                    help="the CMake build folder whose engine made the results (its flags are recorded)")
    ap.add_argument("--partial", action="store_true",
                    help="merge the plan's finished runs into the committed collection (docs/reference_data.md)")
    ap.add_argument("--profile", help="--partial: the profile (default: the --out folder's name)")
    a = ap.parse_args(argv)
    try:
        if a.out.resolve().is_relative_to(a.results.resolve()):
            raise Bad(f"{a.out}: inside the results folder {a.results}")
        if a.partial:
            done = collect_partial(a.results, a.out, a.build_dir, a.profile or a.out.resolve().name)
        elif a.profile:
            raise Bad("--profile: only with --partial (a full collection takes the manifest's)")
        else:
            done = collect(a.results, a.out, a.build_dir)
    except Bad as e:
        print(f"collect_reference: {e}", file=sys.stderr)
        return 2
    for name in done["meta"].get("build_mismatch", []):
        print(f"collect_reference: {name}: the engine in {a.build_dir} was built from another commit than the "
              "run's: its build is not recorded", file=sys.stderr)
    for why, names in done["meta"].get("tree_warnings", {}).items():
        print(f"collect_reference: {why}: engine_tree null in the record of {', '.join(names)} (its engine is "
              "told by its commit alone)", file=sys.stderr)
    if a.partial:
        for name, why in done["skipped"].items():
            print(f"collect_reference: {name}: not collected: {why}", file=sys.stderr)
        if done["summary_changed"]:
            print(f"collect_reference: {', '.join(done['summary_changed'])}: same digest as committed, but the "
                  "summary differs (the analysis changed since): the committed summary is kept", file=sys.stderr)
        st = done["status"]
        print(f"collect_reference: {len(done['added'])} runs added, {len(done['kept'])} already committed "
              f"(identical) -> {a.out}")
        print(f"  {accumulate.counts_line(st)}")
        if done["wrote_manifest"]:
            print(f"  complete: manifest.json, claims.json and claims.md written from the committed runs; "
                  f"`bash scripts/run.sh fromdata {st['profile']}` regenerates from them")
        elif st["missing"]:
            shown = ", ".join(st["missing"][:8]) + (", ..." if len(st["missing"]) > 8 else "")
            print(f"  missing: {shown} (`bash scripts/run.sh missing {st['profile']}` runs them)")
        return 0
    kb = sorted(p.stat().st_size / 1e3 for p in (a.out / "runs").glob("*/summary.json"))
    print(f"collect_reference: {done['runs']} runs -> {a.out} ({size(a.out) / 1e6:.2f} MB"
          + (f"; summaries {kb[0]:.0f}-{kb[-1]:.0f} kB each)" if kb else ")"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
