"""The claims checker: verdicts on the paper's claims C1–C14 (docs/spec.md §4) from seed ensembles.

    /usr/bin/python3 -m analysis.claims --manifest MANIFEST.json --out-dir DIR

Modules: runs (loading, run gating), ensemble (runs by group/stress/seed, paired
comparisons), verdict (the verdict algebra), crushing / curves / envelope / height / roses
(one per family of claims), registry (the claims), report (claims.json, claims.md).
Definitions: docs/claims.md; thresholds: config/claims.yaml (loaded by analysis/config.py).
"""
from analysis.claims.ensemble import Ensemble
from analysis.claims.registry import CLAIMS, Claim
from analysis.claims.report import check, json_safe, main, render_md
from analysis.claims.runs import RunData, load_runs, run_gates
from analysis.claims.verdict import (FAIL, INCONCLUSIVE, NOT_EVALUABLE, PASS, VERDICTS, Comparison,
                                     NotEvaluable, Part, Verdict, judge)
from analysis.config import load_config

__all__ = ["Ensemble", "CLAIMS", "Claim", "check", "json_safe", "main", "render_md", "RunData", "load_runs",
           "run_gates", "FAIL", "INCONCLUSIVE", "NOT_EVALUABLE", "PASS", "VERDICTS", "Comparison",
           "NotEvaluable", "Part", "Verdict", "judge", "load_config"]
