"""The one atomic-write helper of the Python code: a reader (or Snakemake, after a killed job)
never sees a half-written output, because the file appears only by a rename."""
from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Callable


def write_atomic(path: str | Path, write: Callable[[Path], None]) -> None:
    """Calls write(tmp) on a temporary path beside `path`, then renames it onto `path`
    (same directory, so the rename is atomic); the temporary file never outlives a failure."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    # keep the suffix last so that writers which pick a format from it (matplotlib) still can
    tmp = path.with_name(f".{path.stem}.tmp-{os.getpid()}{path.suffix}")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_text_atomic(path: str | Path, text: str, encoding: str = "utf-8", errors: str = "strict") -> None:
    write_atomic(path, lambda p: p.write_text(text, encoding=encoding, errors=errors))


def write_text_or_stdout(path: str | Path | None, text: str) -> None:
    """A command's output: atomically to `path`, or to standard output when none is given."""
    if path:
        write_text_atomic(path, text)
    else:
        import sys
        sys.stdout.write(text)


def write_json_atomic(obj, path: str | Path) -> None:
    """obj as indented JSON (NaN/inf refused: JSON has neither) plus a final newline."""
    write_text_atomic(path, json.dumps(obj, indent=1, allow_nan=False) + "\n")
