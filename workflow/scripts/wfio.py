"""Small I/O helpers shared by the workflow scripts: the repository's one atomic writer
(analysis/atomic.py), reachable when a script runs outside Snakemake's PYTHONPATH."""
from __future__ import annotations

import os
import sys

_REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
if _REPO not in sys.path:
    sys.path.insert(0, _REPO)

from analysis.atomic import write_text_atomic as _write  # noqa: E402


def write_text_atomic(path: str, text: str) -> None:
    """Write text to path through a temporary file and a rename, so that an interrupted job
    never leaves a half-written output for Snakemake to mistake for a finished one."""
    _write(path, text)
