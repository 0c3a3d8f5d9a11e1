"""The engine's key list (workflow/schemas/engine_keys.json and the key tables of
docs/shear.md, both generated from `crushbox keys`)
and the check of every planned run config against it (a typo under `run:` must
fail before any job starts, naming the key; the dry run itself: test_workflow.py)."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from runs import Plan, deep_merge

REPO = Path(__file__).resolve().parents[2]
ENGINE = REPO / os.environ.get("CRUSHBOX_BUILD", "build") / "engine" / "crushbox"
SCRIPT = REPO / "workflow" / "scripts" / "engine_keys.py"
DOCS_SCRIPT = REPO / "workflow" / "scripts" / "docs_keys.py"
KEYS = json.loads((REPO / "workflow" / "schemas" / "engine_keys.json").read_text())


def plan(*overlays):
    cfg = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    for o in overlays:
        cfg = deep_merge(cfg, o if isinstance(o, dict) else yaml.safe_load((REPO / "config" / "profiles" / f"{o}.yaml").read_text()))
    return Plan(cfg)


@pytest.mark.skipif(not os.access(ENGINE, os.X_OK), reason="engine not built")
def test_key_list_is_the_engines():
    p = subprocess.run([sys.executable, str(SCRIPT), "--engine", str(ENGINE), "--check"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr


@pytest.mark.skipif(not os.access(ENGINE, os.X_OK), reason="engine not built")
def test_the_docs_key_tables_are_the_engines():
    p = subprocess.run([sys.executable, str(DOCS_SCRIPT), "--engine", str(ENGINE), "--check"],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr


@pytest.mark.parametrize("profile", [(), ("smoke",), ("default",), ("study_scatter",), ("study_start",)])
def test_the_profiles_use_only_engine_keys(profile):
    assert plan(*profile).engine_key_errors(KEYS) == []


@pytest.mark.parametrize("overlay, key", [
    ({"main": {"run": {"box": {"widht_mm": 88}}}}, "main.run.box.widht_mm: not an engine run key"),
    ({"validation": {"run": {"shear": {"velocty_mm_s": 5}}}}, "validation.run.shear.velocty_mm_s"),
    ({"main": {"run": {"specimen": {"gradation": [{"size_mm": 4, "percent_passing": 0},
                                                  {"size_m": 6, "percent_passing": 100}]}}}},
     "main.run.specimen.gradation[1].size_m"),
    ({"main": {"shear_by_group": {"q3.00": {"velocty_mm_s": 100}}}}, "main.shear_by_group.q3.00.velocty_mm_s"),
])
def test_a_misspelt_key_is_named_where_the_profile_has_it(overlay, key):
    errors = plan("smoke", overlay).engine_key_errors(KEYS)
    assert len(errors) == 1 and errors[0].startswith(key), errors
