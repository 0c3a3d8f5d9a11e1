"""Data flow one way (docs/ARCHITECTURE.md): config → engine → HDF5 → analysis → figures →
claims. Nothing upstream of the claims imports the claims package, and the figures take the
manifest reader and the metrics' values from analysis/, not from the claims."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
UPSTREAM = sorted([*REPO.glob("analysis/*.py"), *REPO.glob("figures/*.py"), *REPO.glob("workflow/scripts/*.py")])


def imported_modules(path: Path) -> set[str]:
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            out.add(node.module)
            out |= {f"{node.module}.{a.name}" for a in node.names}
    return out


@pytest.mark.parametrize("path", UPSTREAM, ids=lambda p: str(p.relative_to(REPO)))
def test_nothing_upstream_imports_the_claims(path):
    bad = sorted(m for m in imported_modules(path) if m == "analysis.claims" or m.startswith("analysis.claims."))
    assert not bad, f"{path.relative_to(REPO)} imports {bad}: data must flow analysis → figures → claims"


def test_one_manifest_reader():
    """figures/common.py and the claims take the manifest's paths from analysis.manifest."""
    for rel in ("figures/common.py", "analysis/claims/runs.py"):
        text = (REPO / rel).read_text(encoding="utf-8")
        assert "from analysis.manifest import" in text, rel
        assert "def resolve(" not in text and "def load_manifest(" not in text, rel
