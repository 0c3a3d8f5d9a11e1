"""What a reference record says about where a result came from (docs/reference_data.md):
the run's config digests, the commits, the machine and the build. Shared by
collect_reference.py and audit_run.py; no Snakemake needed."""
from __future__ import annotations

import functools
import hashlib
import json
import os
import re
import subprocess
from datetime import datetime
from pathlib import Path

import h5py
import yaml

from runs import deep_merge

REPO = Path(__file__).resolve().parents[2]
REFERENCE = REPO / "data" / "reference"
PAPER = "paper"   # the profile of config/config.yaml alone, no overlay


def config_digest(cfg: dict) -> str:
    """The workflow's digest of an engine run config (workflow/rules/common.smk config_digest,
    the param that reruns a job when its config changes), so that a record and a rerun can
    tell whether they started from the same config."""
    return hashlib.sha256(json.dumps(cfg, sort_keys=True).encode()).hexdigest()[:16]


def config_file_digest(path: Path) -> str:
    """config_digest of a run config YAML written by make_run_config.py (it round-trips)."""
    with open(path, encoding="utf-8") as f:
        return config_digest(yaml.safe_load(f))


def profiles() -> list[str]:
    return sorted([PAPER] + [p.stem for p in (REPO / "config" / "profiles").glob("*.yaml")])


def overlay(profile: str) -> Path | None:
    """The --configfile of a profile (None for the paper profile); ValueError if unknown."""
    if profile == PAPER:
        return None
    p = REPO / "config" / "profiles" / f"{profile}.yaml"
    if not p.is_file():
        raise ValueError(f"profile {profile!r}: no config/profiles/{profile}.yaml (profiles: {', '.join(profiles())})")
    return p


def profile_config(profile: str) -> dict:
    """The merged config Snakemake builds for a profile: config/config.yaml, then the overlay
    merged key by key (mappings merge, lists and values replace: docs/workflow.md)."""
    with open(REPO / "config" / "config.yaml", encoding="utf-8") as f:
        cfg = yaml.safe_load(f)
    ov = overlay(profile)
    if ov is not None:
        with open(ov, encoding="utf-8") as f:
            cfg = deep_merge(cfg, yaml.safe_load(f) or {})
    return cfg


def git_head() -> dict:
    """The repository's commit now, and whether the analysis and workflow differ from it."""
    def git(*args):
        r = subprocess.run(["git", *args], cwd=REPO, capture_output=True, text=True)
        return r.stdout.strip() if r.returncode == 0 else None
    status = git("status", "--porcelain", "--untracked-files=no", "--", "analysis", "workflow", "config", "figures")
    return {"commit": git("rev-parse", "HEAD") or "unknown", "dirty": bool(status)}


@functools.lru_cache(maxsize=None)   # asked once per run of a collection, for a handful of commits
def engine_tree(engine_commit: str | None) -> tuple[str | None, str | None]:
    """(the git tree hash of engine/ at the commit an engine was built from, None) or (None, why
    not). Runs from different commits with the same engine sources have the same tree, so an
    accumulated profile can tell that they are one engine (docs/reference_data.md). A
    `-dirty` stamp (engine sources differing from the commit) has no tree to name."""
    if not engine_commit or engine_commit == "unknown":
        return None, "the result names no engine commit"
    if engine_commit.endswith("-dirty"):
        return None, f"engine {engine_commit} was built from uncommitted engine sources"
    r = subprocess.run(["git", "rev-parse", "--verify", "--quiet", f"{engine_commit}^{{commit}}"],
                       cwd=REPO, capture_output=True, text=True)
    if r.returncode != 0:
        return None, f"engine commit {engine_commit} is not in this repository"
    r = subprocess.run(["git", "rev-parse", "--verify", "--quiet", f"{r.stdout.strip()}:engine"],
                       cwd=REPO, capture_output=True, text=True)
    if r.returncode != 0:
        return None, f"commit {engine_commit} has no engine/ folder"
    return r.stdout.strip(), None


def engine_identity(run: dict) -> dict:
    """engine_commit and engine_tree of a record's `run` section; a record collected before
    engine_tree was recorded gets it from its commit now."""
    tree = run["engine_tree"] if "engine_tree" in run else engine_tree(run.get("engine_commit"))[0]
    return {"engine_commit": run.get("engine_commit"), "engine_tree": tree}


def same_engine(a: dict, b: dict) -> bool:
    """Two engine identities are one engine: equal trees, or, where a tree is unknown, equal commits."""
    if a["engine_tree"] is not None and b["engine_tree"] is not None:
        return a["engine_tree"] == b["engine_tree"]
    return a["engine_commit"] == b["engine_commit"]


def machine() -> dict:
    """`lscpu`'s model name, family and model: the CPU whose libm variants and ISA ran the engine."""
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=True,
                             env=dict(os.environ, LC_ALL="C")).stdout
    except (OSError, subprocess.CalledProcessError):
        return {"model_name": "unknown", "cpu_family": None, "model": None}
    fields = dict(re.findall(r"^([^:\n]+):\s*(.*)$", out, flags=re.M))
    return {"model_name": fields.get("Model name", "unknown"), "cpu_family": fields.get("CPU family"),
            "model": fields.get("Model")}


def build_info(build_dir: str | Path) -> dict:
    """How a CMake build folder builds the engine: -march=native or not, type, compiler, and
    the commit its binary was stamped with (cmake/commit_stamp.cmake)."""
    b = Path(build_dir)
    cache = {}
    try:
        for line in (b / "CMakeCache.txt").read_text(encoding="utf-8").splitlines():
            m = re.match(r"^([A-Za-z0-9_]+):[A-Z]+=(.*)$", line)
            if m:
                cache[m.group(1)] = m.group(2)
    except OSError:
        pass
    version = None
    for f in sorted(b.glob("CMakeFiles/*/CMakeCXXCompiler.cmake")):
        m = re.search(r'set\(CMAKE_CXX_COMPILER_VERSION "([^"]*)"\)', f.read_text(encoding="utf-8"))
        if m:
            version = m.group(1)
    stamp = None
    try:
        m = re.search(r'CRUSHBOX_GIT_COMMIT "([^"]*)"',
                      (b / "engine" / "generated" / "crushbox_commit.h").read_text(encoding="utf-8"))
        stamp = m.group(1) if m else None
    except OSError:
        pass
    native = cache.get("CRUSHBOX_NATIVE")
    return {"native": None if native is None else native.upper() in ("ON", "TRUE", "1", "YES"),
            "build_type": cache.get("CMAKE_BUILD_TYPE"), "cxx_compiler": cache.get("CMAKE_CXX_COMPILER"),
            "cxx_compiler_version": version, "engine_commit": stamp}


def result_provenance(path: str | Path) -> dict:
    """Engine commit, version, threads and wall time of a shear result (its /provenance, the
    root attributes when the run left it out)."""
    def text(v):
        return v.decode() if isinstance(v, bytes) else (None if v is None else str(v))
    with h5py.File(path, "r") as f:
        prov = dict(f["provenance"].attrs) if "provenance" in f else {}
        root = dict(f.attrs)
    out = {"engine_commit": text(prov.get("crushbox_git_commit", root.get("crushbox_git_commit"))),
           "engine_version": text(prov.get("crushbox_version", root.get("crushbox_version"))),
           "threads": None if "threads" not in prov else int(prov["threads"]), "wall_time_s": None}
    try:
        t0, t1 = (datetime.fromisoformat(text(prov[k]).replace("Z", "+00:00")) for k in ("start_utc", "end_utc"))
        out["wall_time_s"] = (t1 - t0).total_seconds()
    except (KeyError, ValueError, AttributeError):
        pass
    return out
