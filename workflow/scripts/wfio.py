"""Small I/O helpers shared by the workflow scripts."""
from __future__ import annotations

import os


def write_text_atomic(path: str, text: str) -> None:
    """Write text to path through a temporary file and a rename, so that an interrupted job
    never leaves a half-written output for Snakemake to mistake for a finished one."""
    tmp = f"{path}.tmp-{os.getpid()}"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)
