"""docs/parameters.md is generated (workflow/scripts/docs_parameters.py) from the paper
profile's run plan, resolved by the built engine, and docs/shear.md: it must be current."""
import os
import subprocess
import sys

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ENGINE = os.path.join(REPO, os.environ.get("CRUSHBOX_BUILD", "build"), "engine", "crushbox")
SCRIPT = os.path.join(REPO, "workflow", "scripts", "docs_parameters.py")


@pytest.mark.skipif(not os.access(ENGINE, os.X_OK), reason="engine not built")
def test_parameters_doc_is_current():
    p = subprocess.run([sys.executable, SCRIPT, "--engine", ENGINE, "--check"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr


@pytest.mark.skipif(not os.access(ENGINE, os.X_OK), reason="engine not built")
def test_parameters_doc_content(tmp_path):
    out = tmp_path / "p.md"
    p = subprocess.run([sys.executable, SCRIPT, "--engine", ENGINE, "-o", str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    text = out.read_text()
    # a value that differs between runs (the axial stress), one that is shared (kn), and a
    # key whose source is a documented decision (the shear-stage damping frame)
    assert "| `axial_stress_kPa` |" in text and "varies" in text
    assert "| `contact.kn_N_m` | `5.5e+08` |" in text
    assert "| `shear.damping_frame` | `box_halves` |" in text
    assert "not in docs/shear.md" not in text, "a resolved key has no row in docs/shear.md"


def test_bad_engine_is_a_clear_error(tmp_path):
    p = subprocess.run([sys.executable, SCRIPT, "--engine", str(tmp_path / "nope"), "--check"],
                       capture_output=True, text=True)
    assert p.returncode == 2 and "engine not found" in p.stderr
