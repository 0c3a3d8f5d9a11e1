"""Every claim on the ensemble, and the report: claims.json (everything) and claims.md (one
row per claim a reviewer reads in a minute, the details below), headed by the protocol and
the rate-independence verdict of analysis.rate.

    /usr/bin/python3 -m analysis.claims --manifest MANIFEST.json --out-dir DIR
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from analysis import metrics, rate
from analysis.atomic import write_text_atomic
from analysis.claims.crushing import tension
from analysis.claims.ensemble import Ensemble, uses_onset
from analysis.claims.registry import CLAIMS, Claim
from analysis.claims.runs import ONSET_ONLY_CHECK, RunData, load_runs, protocol
from analysis.claims.verdict import NOT_EVALUABLE, VERDICTS, NotEvaluable, Verdict
from analysis.config import check_config, load_config
from analysis.manifest import run_of


def evaluate(claim: Claim, E: Ensemble, cfg: dict) -> Verdict:
    """One claim; missing data becomes 'not evaluable' with the reason."""
    try:
        return claim.evaluate(E, cfg)
    except NotEvaluable as e:
        return Verdict(claim.id, NOT_EVALUABLE, str(e))


def label(v: dict) -> str:
    """The verdict as the page shows it: gated ones say why."""
    return "not evaluable: run checks" if v["verdict"] == NOT_EVALUABLE and v.get("gates") else v["verdict"]


def onset_parts(report: dict) -> str:
    """The claim parts with a comparison reading the crushing onset, as "C7 (part), ..."."""
    out = [f"{e['id']} ({p['name']})" for e in report["claims"] for p in e["parts"]
           if any(uses_onset(c["quantity"]) for c in p["comparisons"])]
    return ", ".join(out) or "none in this profile"


def agree_label(e: dict) -> str:
    """"a/n" seeds agreeing in every comparison, and the count without the reversal checks
    the ensemble passed when that differs (verdict.seeds_agree)."""
    a, n = e.get("seeds_agree") or [0, 0]
    b = (e.get("seeds_agree_trends") or [a, n])[0]
    return f"{a}/{n}" + (f" (every step), {b}/{n} (trends)" if b != a else "")


def check(runs: list[RunData], cfg: dict) -> dict:
    E = Ensemble(runs, cfg)
    out = []
    for claim in CLAIMS:
        v = evaluate(claim, E, cfg)
        parts = [{"name": p.name, "verdict": p.verdict, "ungated": p.ungated, "detail": p.detail, "power": p.power,
                  "comparisons": [{k: getattr(c, k) for k in ("label", "quantity", "values", "mean", "se", "t", "dof",
                                                              "method", "p_pass", "p_fail", "fail_level", "censored", "sides",
                                                              "margin", "band", "unit", "verdict", "ungated", "sd_source",
                                                              "runs", "gated", "only_fails")}
                                  for c in p.comparisons]} for p in v.parts]
        out.append({"id": claim.id, "section": claim.section, "claim": claim.spec, "paper_words": claim.words,
                    "paper": claim.paper, "ours": v.ours, "figures": list(claim.figures), "verdict": v.verdict,
                    "reason": v.reason, "parts": parts, "numbers": v.numbers, "runs": v.runs,
                    "gates": v.gates, "seeds_agree": list(v.agree), "seeds_agree_trends": list(v.agree_trends),
                    "ungated": v.ungated, "family": v.family})
    for e in out:
        e["label"] = label(e)
        e["agree_label"] = agree_label(e)
    counts = {k: sum(1 for e in out if e["verdict"] == k) for k in VERDICTS}
    return {"claims": out, "counts": counts, "tension": tension(E, cfg), "seeds": E.seeds(),
            "protocol": protocol(runs), "protocol_text": protocol_text(protocol(runs), E.seeds()),
            "run_checks": {"gated": E.gates, **cfg.get("run_checks", {})},
            "ensemble": cfg["ensemble"], "onset": onset_context(runs, cfg)}


def rate_evidence(manifest: dict, where: str) -> tuple[list[dict], list[str]]:
    """The rate-independence verdicts (analysis.rate: the ensemble test of 0.5× against 1× the
    velocity) of the manifest's kind-'rate' runs, one per group and stress; what cannot be
    read becomes a problem, not a verdict."""
    try:
        runs = [run_of(e, where, i) for i, e in enumerate(manifest.get("runs", [])) if e.get("kind") == "rate"]
        cells = rate.study(runs)
    except SystemExit as e:
        return [], [f"rate evidence: {e}"]
    return [{"group": c["group"], "sigma_kPa": c["sigma_kPa"], **c["verdict"]} for c in cells], []


def rate_line(cells: list[dict], evidence: str | None = None) -> str:
    """The claims page's sentence on rate independence (docs/spec.md §2.4); `evidence` is where
    the rate test of a profile without rate runs is (the profile's rate.evidence)."""
    head = ("**Rate independence** (docs/spec.md §2.4; analysis/rate.py: the ensemble test of 0.5× against 1× "
            "the shear velocity): ")
    if not cells:
        return head + "no rate runs in this profile" + (f"; its protocol's rate test: {evidence}." if evidence
                                                         else ", and it names no rate test of its protocol.")
    return head + "; ".join(f"{c['group']} at {c['sigma_kPa']:g} kPa **{c['verdict']}** ({c['seeds'][0]}/"
                            f"{c['seeds'][1]} seeds)" for c in cells) + "."


def onset_context(runs: list[RunData], cfg: dict) -> dict:
    """What the onset fraction means for these specimens (the weak tail, config/claims.yaml)."""
    f = cfg["analysis"]["onset_fraction"]
    br = [r for r in runs if r.breakable]
    n0 = max((r.originals for r in br), default=0)
    if not br or not n0:
        return {"fraction": f}
    m = br[0].s.get("weibull_modulus") or 3.3
    d0, d = 3e-3, 5e-3  # docs/spec.md §2.2's d0 and the originals' size, as config/claims.yaml argues
    return {"fraction": f, "originals": n0, "count": metrics.onset_count(n0, f),
            "strength_of_weakest_fraction_q0": metrics.weakest_strength_ratio(f, m, d, d0),
            "strength_of_weakest_one_q0": metrics.weakest_strength_ratio(1.0 / n0, m, d, d0)}


def _rng(x, fmt="{:g}"):
    if not x:
        return "–"
    lo, hi = x
    return fmt.format(lo) if lo == hi else f"{fmt.format(lo)}–{fmt.format(hi)}"


def _zone(pr: dict) -> str:
    """The crushing zone's damping where it is not the local damping (shear.crush_damping)."""
    z = pr.get("crush_damping")
    return f" (crushing zone {_rng(z)})" if z and z != pr.get("local_damping") else ""


def protocol_text(pr: dict, seeds: list[int]) -> str:
    """The protocol the verdicts rest on, as one sentence: the claims page's header, and the
    index's, which reads it from claims.json (`protocol_text`)."""
    gd = pr.get("growth_duration_s")
    growth = _rng([x * 1e3 for x in gd], "{:.3g}") + " ms" if gd else "–"
    return (f"shear velocity {_rng(pr.get('shear_velocity_mm_s'))} mm/s, inertial number (median) "
            f"{_rng(pr.get('inertial_number_median'), '{:.2g}')}, stiffness scale {_rng(pr.get('stiffness_scale'))}, "
            f"local damping {_rng(pr.get('local_damping'))}{_zone(pr)}, growth {growth}; "
            f"seeds {', '.join(map(str, seeds)) or '–'}")


def render_md(report: dict, profile: str, commit: str) -> str:
    pr = report.get("protocol", {})
    ens = report.get("ensemble", {})
    on = report.get("onset", {})
    L = [f"# Claims of the paper, checked on profile `{profile}`", "",
         f"Commit `{commit}`. **Protocol:** {protocol_text(pr, report.get('seeds', []))}.",
         "",
         "Verdicts: " + ", ".join(f"{n} {v}" for v, n in report["counts"].items()) + ". A part passes when the "
         f"ensemble mean holds with a margin of t·SE (one-sided α = {ens.get('alpha')}, scatter measured over the "
         "seeds, paired within a seed's specimens), fails when its opposite does, and is inconclusive otherwise; "
         "with one seed nothing is measured and comparisons are inconclusive. Definitions: docs/claims.md; "
         "thresholds: config/claims.yaml.", ""]
    if "rate" in report:
        L += [rate_line(report["rate"], report.get("rate_evidence")), ""]
    if on.get("count"):
        L += [f"Crushing onset: the displacement at which {on['fraction']:.0%} of the originals ({on['count']} of "
              f"{on['originals']}) have crushed, first-step crushes left out; the weakest {on['fraction']:.0%} are "
              f"weaker than {on['strength_of_weakest_fraction_q0']:.3f}·q0, the weakest one "
              f"{on['strength_of_weakest_one_q0']:.3f}·q0 (Weibull). The first event is given in claims.json.", ""]
    if report.get("problems"):
        L += ["**Inputs missing:** " + "; ".join(report["problems"]), ""]
    gated = report.get("run_checks", {}).get("gated", {})
    if gated:
        reasons: dict[str, list[str]] = {}
        for n, w in gated.items():
            for why in w.split("; "):
                reasons.setdefault(why.split(":")[0], []).append(n)
        L += [f"**Run checks:** {len(gated)} runs fail them (config/claims.yaml `run_checks`; each run's reasons "
              "in claims.json `run_checks.gated`); a verdict resting on one is *not evaluable: run checks*: "
              + "; ".join(f"{k} {len(v)} runs" + (f" (these gate only the comparisons reading the crushing onset: "
                                                   f"{onset_parts(report)})" if k == ONSET_ONLY_CHECK else "")
                          for k, v in reasons.items()), ""]
    L += ["| claim | verdict | ours | paper | seeds agree | figure |", "|---|---|---|---|---|---|"]
    for e in report["claims"]:
        figs = ", ".join(f"[{f}](figures/{f}.png)" for f in e["figures"])
        shown = e["label"] + (f" (without the gate: {e['ungated']})" if e.get("ungated") else "")
        L.append(f"| {e['id']}: {e['claim']} | **{shown}** | {_cell(e.get('ours') or e['reason'] or '–')} | "
                 f"{_cell(e.get('paper', ''))} | {e.get('agree_label') or agree_label(e)} | {figs} |")
    L += ["", "## Details", ""]
    for e in report["claims"]:
        L += [f"### {e['id']} — {e['label']}", "", f"> {e['paper_words']} (paper §{e['section']})", ""]
        if e["gates"]:
            L.append("- run checks: " + e["reason"].split(". ")[0])
        for p in e["parts"]:
            v = p["verdict"] + (f" (without the gate: {p['ungated']})" if p["verdict"] == NOT_EVALUABLE
                                and p.get("ungated") and p["ungated"] != NOT_EVALUABLE else "")
            L.append(f"- {p['name']}: **{v}** — {_cell(p['detail'])}")
        if not e["parts"]:
            L.append(f"- {e['reason']}")
        L.append("")
    L += ["## The C3/C4 tension (docs/spec.md §4)", "",
          "With Weibull strengths an original particle of size d survives its largest octahedral stress Q_i "
          "with probability exp(−(d/d0)³·(Q_i/q0)^m). Were the stress histories the same as in the q0 = 3.0 MPa "
          "group, raising q0 would scale every exponent by k = (3.0/q0)^m, and the crushed fraction F would be "
          "at least k·F_3.0 (docs/spec.md §4's bound; 1 − e^(−x) is concave) and, sharper, at least 1 − (1 − F_3.0)^k "
          "(y ↦ 1 − (1 − y)^k is convex). A measured fraction below these bounds means crushing changed the "
          "stress histories (cascades, load shed), the only way C3 and C4 can hold together. Ensemble means.", ""]
    if report["tension"]:
        L += ["| σ [kPa] | group | F at q0 = 3.0 MPa | k | bound k·F | bound 1−(1−F)^k | measured F | below bound | seeds |",
              "|---|---|---|---|---|---|---|---|---|"]
        for t in report["tension"]:
            L.append(f"| {t['sigma_kPa']:g} | {t['group']} | {t['reference_fraction']:.1%} | {t['k']:.3f} | "
                     f"{t['linear_bound']:.1%} | {t['jensen_bound']:.1%} | {t['measured']:.1%} | "
                     f"{'yes' if t['below_bound'] else 'no'} | {t['seeds']} |")
    else:
        L.append("Not evaluable on this profile: no q0 = 3.0 MPa run with a stronger group at the same stress.")
    return "\n".join(L) + "\n"


def _cell(text: str) -> str:
    return str(text).replace("|", "/").replace("\n", " ")


def json_safe(x):
    """NaN and inf become null (JSON has neither); tuples lists; dict keys strings."""
    if isinstance(x, dict):
        return {str(k): json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [json_safe(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Verdicts on the paper's claims C1–C14.")
    ap.add_argument("--manifest", required=True, type=Path)
    ap.add_argument("--out-dir", required=True, type=Path)
    a = ap.parse_args(argv)
    try:
        manifest = json.loads(a.manifest.read_text(encoding="utf-8"))
        cfg = check_config(manifest["claims"], f"{a.manifest}: claims") if manifest.get("claims") else load_config()
    except (OSError, ValueError) as e:
        print(f"claims: {a.manifest}: {e}", file=sys.stderr)
        return 2
    runs, problems = load_runs(manifest, str(a.manifest))
    report = check(runs, cfg)
    report["rate"], rate_problems = rate_evidence(manifest, str(a.manifest))
    report.update({"profile": manifest.get("profile"), "commit": manifest.get("commit"),
                   "rate_evidence": manifest.get("rate_evidence"),
                   "problems": problems + rate_problems, "config": cfg})
    write_text_atomic(a.out_dir / "claims.json",
                      json.dumps(json_safe(report), indent=1, allow_nan=False, default=str) + "\n")
    write_text_atomic(a.out_dir / "claims.md", render_md(report, str(manifest.get("profile")),
                                                         str(manifest.get("commit"))))
    for p in problems:
        print(f"claims: warning: {p}", file=sys.stderr)
    return 0

