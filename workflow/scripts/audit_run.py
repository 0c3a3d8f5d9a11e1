#!/usr/bin/python3
"""Rerun one run of a profile from scratch and compare its content digest with the committed
reference (docs/reference_data.md). `bash scripts/run.sh audit RUN [PROFILE]` builds the
engine and calls this.

    audit_run.py RUN [--profile default] --build-dir DIR [--cores N] [--keep]
    audit_run.py RUN [--profile default] --check           only check the names (exit 0 or 2)
    audit_run.py RUN [--profile default] --result FILE.h5  compare an existing result, no rerun

The rerun is the workflow's own: Snakemake on the single target results/<profile>/runs/<RUN>.h5
in a temporary folder (its run_config, prepare and shear rules, the profile's config, the
engine of DIR), so the run gets exactly the run configs the workflow gives it and prepares
its specimen anew. The folder has its own .snakemake, so no lock of the checkout is taken.

Prints `identical` or the first item that differs (analysis/digest.py). Exit status: 0
identical, 1 different, 2 bad input (an unknown profile or run, no reference, no engine),
3 the rerun itself failed (its log is kept and named).
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import refdata
import wfio  # noqa: F401  (imported for its effect: the repository on sys.path, for analysis/)
from analysis import digest  # noqa: E402
from runs import Plan  # noqa: E402

REPO = refdata.REPO


class Bad(Exception):
    pass


def rel(p: Path) -> str:
    """A path as messages name it: from the repository root when inside it."""
    try:
        return str(Path(p).resolve().relative_to(REPO))
    except ValueError:
        return str(p)


def _names(xs, n=80) -> str:
    xs = list(xs)
    return ", ".join(xs) if len(xs) <= n else ", ".join(xs[:n]) + f", ... ({len(xs)} in all)"


def resolve(run: str, profile: str, reference: Path) -> dict:
    """The reference record and the planned run; Bad naming what was asked and what exists."""
    try:
        plan = Plan(refdata.profile_config(profile))
    except ValueError as e:
        raise Bad(str(e)) from None
    ref_dir = reference / profile
    if not (ref_dir / "runs").is_dir():
        have = sorted(p.name for p in reference.iterdir() if (p / "runs").is_dir()) if reference.is_dir() else []
        raise Bad(f"profile {profile}: no reference data ({rel(ref_dir)}/runs missing; "
                  f"collected: {_names(have) or 'none'}); "
                  f"collect it with `bash scripts/run.sh refdata {profile}` after its workflow has run")
    ref_runs = sorted(p.name for p in (ref_dir / "runs").iterdir() if (p / "digest.json").is_file())
    if run not in ref_runs:
        raise Bad(f"run {run!r}: not a reference run of profile {profile} (in {rel(ref_dir)}/runs: {_names(ref_runs)})")
    sims = [e["name"] for e in plan.simulations()]
    if run not in sims:
        raise Bad(f"run {run!r}: has a reference in {rel(ref_dir)} but is not a run of profile {profile}'s plan now "
                  f"(workflow/scripts/runs.py; its runs: {_names(sims)})")
    try:
        rec, items = digest.load_record(ref_dir / "runs" / run / "digest.json")
    except digest.DigestError as e:
        raise Bad(str(e)) from None
    e = plan.simulation(run)
    return {"plan": plan, "entry": e, "record": rec, "items": items,
            "config_digest": refdata.config_digest(e["config"]),
            "state_config_digest": refdata.config_digest(plan.run_config(e["state"]))}


def rerun(run: str, profile: str, plan: Plan, build_dir: Path, cores: int, work: Path) -> Path:
    """The workflow's rules for one target in `work` (run configs, prepare, shear): the result path."""
    snakemake = shutil.which("snakemake")
    if snakemake is None:
        raise Bad("snakemake: not installed (the Debian package `snakemake`)")
    for name in ("config", "workflow"):   # relative paths of the Snakefile and its rules
        (work / name).symlink_to(REPO / name)
    target = f"{plan.root}/runs/{run}.h5"
    cmd = [snakemake, "-s", str(REPO / "workflow" / "Snakefile"), "-d", str(work), "--cores", str(cores)]
    ov = refdata.overlay(profile)
    if ov is not None:
        cmd += ["--configfile", str(ov)]
    cmd += ["--config", f"build_dir={build_dir.resolve()}", "--", target]
    log = work / "audit_snakemake.log"
    with open(log, "w", encoding="utf-8") as f:
        f.write(" ".join(cmd) + "\n")
        f.flush()
        env = dict(os.environ, USER=os.environ.get("USER") or "root")
        rc = subprocess.run(cmd, cwd=work, stdout=f, stderr=subprocess.STDOUT, env=env).returncode
    result = work / target
    if rc != 0 or not result.is_file():
        logs = sorted(str(p) for p in (work / plan.root / "logs").rglob("*.log")) if (work / plan.root).is_dir() else []
        raise RuntimeError(f"the rerun failed (snakemake exit status {rc}); its log: {log}"
                           + (f"; job logs: {', '.join(logs)}" if logs else ""))
    return result


def context(record: dict, result: Path, build_dir: Path | None, found: dict) -> list[str]:
    """Where the reference and the rerun came from: what a difference may be due to."""
    ref = record.get("run", {})
    prov = refdata.result_provenance(result)
    mach = refdata.machine()
    build = refdata.build_info(build_dir) if build_dir is not None else None
    rb = ref.get("build") or {}

    def flags(b):
        if not b or b.get("native") is None:
            return "unknown"
        return " ".join(x for x in ("native" if b["native"] else "generic", b.get("cxx_compiler_version")) if x)
    cpu = ref.get("cpu") or {}
    lines = [f"  engine {prov['engine_commit']} (reference {ref.get('engine_commit')}), "
             f"machine {mach['model_name']} family {mach['cpu_family']} model {mach['model']} "
             f"(reference {ref.get('machine')} family {cpu.get('cpu_family')} model {cpu.get('model')})",
             f"  build {flags(build)} (reference {flags(rb)})"]
    for key in ("config_digest", "state_config_digest"):
        if ref.get(key) is not None and found.get(key) is not None and ref[key] != found[key]:
            lines.append(f"  note: the profile's {key.replace('_', ' ')} is {found[key]} now, the reference's "
                         f"{ref[key]}: the run's inputs changed since it was collected")
    return lines


def local_amount(run: str, new: Path, new_items, plan: Plan, ref_digest: str) -> str | None:
    """The amounts, when this checkout has a result with the reference's digest to diff against."""
    local = REPO / plan.result_path(run)
    try:
        its = digest.items(local) if local.is_file() else None
    except digest.DigestError:
        its = None
    if its is None or digest.file_digest(its) != ref_digest:
        return None
    d = digest.differences(new_items, its, new, local)
    return f"  against {rel(local)} (it has the reference's digest): {d[0].line()}" if d else None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", help="a run name, e.g. unbreakable_s250 (data/reference/<profile>/runs/)")
    ap.add_argument("--profile", default="default", help="profile (config/profiles/<name>.yaml, or paper)")
    ap.add_argument("--build-dir", type=Path, help="CMake build folder of the engine to rerun with")
    ap.add_argument("--cores", type=int, default=1, help="Snakemake --cores (the bytes do not depend on it)")
    ap.add_argument("--reference", type=Path, default=refdata.REFERENCE, help="reference root (data/reference)")
    ap.add_argument("--check", action="store_true", help="only check the run, profile and reference")
    ap.add_argument("--result", type=Path, help="compare this result instead of rerunning")
    ap.add_argument("--keep", action="store_true", help="keep the temporary folder (its path is printed)")
    a = ap.parse_args(argv)
    try:
        found = resolve(a.run, a.profile, a.reference)
        if a.check:
            return 0
        if a.result is None:
            if a.build_dir is None:
                raise Bad("--build-dir: required for a rerun (the folder whose engine/crushbox runs it)")
            engine = a.build_dir / "engine" / "crushbox"
            if not engine.is_file():
                raise Bad(f"{engine}: no engine binary (build it first: bash scripts/run.sh audit builds one)")
        elif not a.result.is_file():
            raise Bad(f"{a.result}: no such file")
    except Bad as e:
        print(f"audit: {e}", file=sys.stderr)
        return 2
    work, status = None, 3
    t0 = time.monotonic()
    try:
        if a.result is None:
            work = Path(tempfile.mkdtemp(prefix=f"crushbox-audit-{a.profile}-{a.run}-"))
            result = rerun(a.run, a.profile, found["plan"], a.build_dir, a.cores, work)
            print(f"audit {a.profile}/{a.run}: prepared {found['entry']['state']} and sheared it in {work} "
                  f"({time.monotonic() - t0:.0f} s)")
        else:
            result = a.result
            print(f"audit {a.profile}/{a.run}: {result}")
        try:
            items = digest.items(result)
        except digest.DigestError as e:
            raise Bad(str(e)) from None
        ref_digest = found["record"]["digest"]
        lines = context(found["record"], result, a.build_dir if a.result is None else None, found)
        if digest.file_digest(items) == ref_digest:
            print(f"identical (digest {ref_digest})")
            status = 0
        else:
            diffs = digest.differences(items, found["items"])
            print(f"differs: {diffs[0].line()}" if diffs else "differs: the digests differ but no item does")
            what = "rerun" if a.result is None else "result"
            print(f"  {len(diffs)} of {len(found['items'])} items differ (A: this {what}, B: the reference "
                  f"{rel(a.reference / a.profile / 'runs' / a.run / 'digest.json')})")
            extra = local_amount(a.run, result, items, found["plan"], ref_digest)
            if extra:
                print(extra)
            status = 1
        print("\n".join(lines))
        return status
    except Bad as e:
        print(f"audit: {e}", file=sys.stderr)
        status = 2
        return status
    except RuntimeError as e:   # the rerun failed: its folder stays for the logs
        print(f"audit {a.profile}/{a.run}: {e}", file=sys.stderr)
        return 3
    finally:
        if work is not None and status != 3:
            if a.keep:
                print(f"  kept {work}")
            else:
                shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
