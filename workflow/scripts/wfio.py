"""Small I/O helpers shared by the workflow scripts: the repository's one atomic writer
(analysis/atomic.py), reachable when a script runs outside Snakemake's PYTHONPATH."""
from __future__ import annotations

import os
import sys

_REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
if _REPO not in sys.path:
    sys.path.insert(0, _REPO)

# Re-exported for the scripts (`from wfio import write_text_atomic`): a temporary file and a
# rename, so that an interrupted job never leaves a half-written output for Snakemake.
from analysis.atomic import write_text_atomic, write_text_or_stdout  # noqa: E402,F401


def write_or_check(path: str, text: str, check: bool, name: str) -> int:
    """A generated file: write it (0), or with check compare it with the file on disk and
    say how to regenerate it when it differs (1). `name` is the generating script."""
    if not check:
        write_text_atomic(path, text)
        return 0
    old = open(path, encoding="utf-8").read() if os.path.exists(path) else ""
    if old != text:
        print(f"{name}: {path} is out of date; regenerate with /usr/bin/python3 workflow/scripts/{name}.py",
              file=sys.stderr)
        return 1
    return 0
