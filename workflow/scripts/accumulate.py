#!/usr/bin/python3
"""A profile's runs accumulated across sessions in data/reference/<profile>/ (docs/reference_data.md,
"Accumulating a profile across sessions"): which runs of its plan are committed, which are
missing, and the Snakemake targets of the missing ones. `bash scripts/run.sh missing` calls it.

    accumulate.py status  --profile P [--reference data/reference] [--label TEXT]
    accumulate.py targets --profile P [--reference data/reference] [--build-dir B] [--limit N]

`status` prints one line of counts (committed, missing, stale). `targets` prints the summary
targets results/P/summaries/<run>.json of the missing runs, one a line, in the plan's order (at
most N); with --build-dir it first refuses (exit 2) an engine build whose runs could not be
merged with the committed ones. Exit status: 0 done, 2 bad input (the file and key named).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import refdata
import wfio  # noqa: F401  (imported for its effect: the repository on sys.path, for analysis/)
from analysis import digest  # noqa: E402
from runs import Plan  # noqa: E402

STATUS_FORMAT = "crushbox.reference_status"
STATUS_VERSION = 1


class Bad(Exception):
    pass


def rel(p: Path) -> str:
    try:
        return str(Path(p).resolve().relative_to(refdata.REPO))
    except ValueError:
        return str(p)


def plan_of(profile: str) -> Plan:
    try:
        return Plan(refdata.profile_config(profile))
    except ValueError as e:
        raise Bad(str(e)) from None


def committed_records(ref_dir: Path) -> dict[str, dict]:
    """{run: its digest.json record} of every runs/<run>/ of a collection; Bad naming a broken one."""
    out = {}
    runs = ref_dir / "runs"
    for d in sorted(runs.iterdir()) if runs.is_dir() else []:
        if not d.is_dir():
            continue
        for name in ("summary.json", "digest.json"):
            if not (d / name).is_file():
                raise Bad(f"{rel(d / name)}: missing (a committed run has both files)")
        try:
            rec, _ = digest.load_record(d / "digest.json")
        except digest.DigestError as e:
            raise Bad(str(e)) from None
        if not isinstance(rec.get("run"), dict) or "engine_commit" not in rec["run"]:
            raise Bad(f"{rel(d / 'digest.json')}: key run.engine_commit: missing")
        out[d.name] = rec
    return out


def stale_reason(plan: Plan, name: str, run: dict) -> str | None:
    """Why a committed run is not the plan's run of that name now (its run config or its
    specimen's changed since it was collected), or None."""
    e = plan.simulation(name)
    for key, now in (("config_digest", refdata.config_digest(e["config"])),
                     ("state_config_digest", refdata.config_digest(plan.run_config(e["state"])))):
        if run.get(key) != now:
            return f"{key} {run.get(key)} committed, {now} in the plan now"
    return None


def check_one_engine(identities: dict[str, dict]) -> None:
    """Bad naming two runs when `identities` ({run: engine_identity}) are not one engine."""
    distinct: dict[tuple, str] = {}
    for name, ident in identities.items():
        distinct.setdefault((ident["engine_tree"], ident["engine_commit"]), name)
    keys = list(distinct)
    for i, a in enumerate(keys):
        for b in keys[i + 1:]:
            ia, ib = dict(engine_tree=a[0], engine_commit=a[1]), dict(engine_tree=b[0], engine_commit=b[1])
            if not refdata.same_engine(ia, ib):
                raise Bad(f"run {distinct[a]} ({describe(ia)}) and run {distinct[b]} ({describe(ib)}) come from "
                          "different engines: a profile's runs must come from one engine (the same engine/ "
                          "tree, or where a tree is unknown the same engine commit)")


def describe(ident: dict) -> str:
    tree = ident["engine_tree"]
    return f"engine {ident['engine_commit']}, engine/ tree {tree[:12] if tree else 'unknown'}"


def status(plan: Plan, ref_dir: Path, records: dict[str, dict] | None = None) -> dict:
    """status.json of a collection: the plan's runs (simulations; an alias shares its run's
    files), which are committed, missing or stale, committed runs the plan no longer has, the
    committed runs' engines, and whether the collection is complete."""
    records = committed_records(ref_dir) if records is None else records
    sims = [e["name"] for e in plan.simulations()]
    committed = [n for n in sims if n in records]
    stale = {n: r for n in committed if (r := stale_reason(plan, n, records[n]["run"])) is not None}
    engines: dict[tuple, list[str]] = {}   # by tree; runs without one by their commit
    for n in committed:
        ident = refdata.engine_identity(records[n]["run"])
        key = (ident["engine_tree"], None if ident["engine_tree"] else ident["engine_commit"])
        engines.setdefault(key, []).append(ident["engine_commit"])
    missing = [n for n in sims if n not in records]
    return {
        "format": STATUS_FORMAT, "format_version": STATUS_VERSION, "profile": plan.profile,
        "complete": not missing and not stale,
        "counts": {"plan": len(sims), "committed": len(committed), "missing": len(missing), "stale": len(stale)},
        "plan": sims, "committed": committed, "missing": missing, "stale": stale,
        "not_in_plan": sorted(set(records) - set(sims)),
        "engines": [{"engine_tree": k[0], "engine_commits": sorted(set(v))} for k, v in engines.items()],
    }


def counts_line(st: dict, label: str = "") -> str:
    c = st["counts"]
    line = (f"{st['profile']}{' ' + label if label else ''}: {c['committed']} of {c['plan']} runs committed, "
            f"{c['missing']} missing")
    if c["stale"]:
        line += f", {c['stale']} stale ({', '.join(st['stale'])}: committed from older run configs)"
    return line + (" (complete)" if st["complete"] else "")


def targets(plan: Plan, st: dict, limit: int | None = None) -> list[str]:
    """Snakemake targets of the missing runs: their summaries (the result, its specimen and the
    run configs come along as dependencies)."""
    names = st["missing"] if limit is None else st["missing"][:limit]
    return [plan.summary_path(n) for n in names]


def check_build(build_dir: Path, records: dict[str, dict], profile: str) -> str | None:
    """Bad when the engine of build_dir could not be merged with the committed runs (it is
    refused before hours are spent on runs that collect_reference.py would refuse); a warning
    line when it cannot tell."""
    stamp = refdata.build_info(build_dir)["engine_commit"]
    if stamp is None:
        return f"{build_dir}: no engine commit stamp (not built yet?): its engine is not checked against the committed runs"
    tree, _ = refdata.engine_tree(stamp)
    here = {"engine_commit": stamp, "engine_tree": tree}
    for name, rec in records.items():
        ident = refdata.engine_identity(rec["run"])
        if not refdata.same_engine(here, ident):
            raise Bad(f"the engine of {build_dir} ({describe(here)}) is not the engine of the committed runs of "
                      f"{profile} (run {name}: {describe(ident)}): its runs could not be merged. Build the "
                      "committed runs' engine sources, or collect the whole profile anew with one engine")
    if tree is None:
        return (f"the engine of {build_dir} ({stamp}) has no engine/ tree to name: its runs merge only with runs "
                "of this very commit stamp; build from committed engine sources")
    return None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("what", choices=("status", "targets"))
    ap.add_argument("--profile", required=True)
    ap.add_argument("--reference", type=Path, default=refdata.REFERENCE, help="data/reference")
    ap.add_argument("--label", default="", help="status: a word after the profile's name (before, after)")
    ap.add_argument("--build-dir", type=Path, help="targets: the build whose engine will run them (checked)")
    ap.add_argument("--limit", type=int, help="targets: at most this many runs")
    a = ap.parse_args(argv)
    try:
        if a.limit is not None and a.limit < 1:
            raise Bad(f"--limit {a.limit}: must be at least 1")
        plan = plan_of(a.profile)
        ref_dir = a.reference / a.profile
        records = committed_records(ref_dir)
        st = status(plan, ref_dir, records)
        if a.what == "status":
            print(counts_line(st, a.label))
            return 0
        if a.build_dir is not None and st["missing"]:
            note = check_build(a.build_dir, records, a.profile)
            if note:
                print(f"accumulate: {note}", file=sys.stderr)
        if st["stale"]:
            print(f"accumulate: {', '.join(st['stale'])} of {rel(ref_dir)} are stale (committed from older run "
                  f"configs) and are not rerun: remove their runs/<run>/ folders to run them anew", file=sys.stderr)
        for t in targets(plan, st, a.limit):
            print(t)
        return 0
    except Bad as e:
        print(f"accumulate: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
