"""The one loader of config/claims.yaml (metric parameters, claim thresholds, run checks).

Its own module so that summaries, figures and the claims read the same parameters while data
flows one way: summarise and figures import this, never the claims package.
"""
from __future__ import annotations

from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
CONFIG_PATH = REPO / "config" / "claims.yaml"
REQUIRED = ("analysis", "tolerances", "ensemble", "run_checks")


def check_config(cfg, where: str) -> dict:
    """cfg if it has every section the checker reads; ValueError naming `where` otherwise."""
    if not isinstance(cfg, dict) or any(k not in cfg for k in REQUIRED):
        raise ValueError(f"{where}: a claims config needs the sections {', '.join(REQUIRED)}")
    return cfg


def load_config(path: str | Path | None = None) -> dict:
    """The claims config (config/claims.yaml unless `path`); ValueError if malformed."""
    import yaml  # Debian python3-yaml; imported here so that the metrics need no YAML
    p = Path(path) if path else CONFIG_PATH
    return check_config(yaml.safe_load(p.read_text(encoding="utf-8")), str(p))
