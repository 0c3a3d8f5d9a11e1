"""Snakemake as the workflow tests call it: the Debian command in a checkout, and the job
counts of its dry-run table."""
from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
SNAKEMAKE = shutil.which("snakemake")


def snakemake(*args, cwd=REPO):
    env = dict(os.environ, USER=os.environ.get("USER", "root"))
    return subprocess.run([SNAKEMAKE, *args], cwd=cwd, capture_output=True, text=True, env=env)


def job_counts(out: str) -> dict[str, int]:
    """rule -> jobs, from the `job count` table a dry run prints."""
    counts, on = {}, False
    for line in out.splitlines():
        if line.startswith("job ") and "count" in line:
            on = True
            continue
        if on:
            parts = line.split()
            if not parts or parts[0].startswith("---"):
                continue
            if parts[0] == "total":
                break
            counts[parts[0]] = int(parts[1])
    return counts
