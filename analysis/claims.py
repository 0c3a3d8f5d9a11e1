"""The claims checker: verdicts on the paper's claims C1–C14 (SPEC §4) from run summaries.

    /usr/bin/python3 -m analysis.claims --manifest MANIFEST.json --out-dir DIR

writes DIR/claims.json and DIR/claims.md (atomically). Operational definitions and their
thresholds: docs/claims.md and config/claims.yaml; the manifest's "claims" dict overrides the
file. Each claim is evaluated on a RunSet (one run per (group, axial stress)); with seed runs
(kind "seed") every seed gives a variant RunSet and the report shows the spread of each
number and whether the verdict flips between seeds.
"""
from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from analysis import metrics

REPO = Path(__file__).resolve().parents[1]
CONFIG_PATH = REPO / "config" / "claims.yaml"
VERDICTS = ("pass", "fail", "not evaluable")
UNBREAKABLE = "unbreakable"


def load_config(path: str | Path | None = None) -> dict:
    """The claims config (config/claims.yaml unless `path`); ValueError if malformed."""
    import yaml  # Debian python3-yaml; imported here so the metrics need no YAML
    p = Path(path) if path else CONFIG_PATH
    cfg = yaml.safe_load(p.read_text(encoding="utf-8"))
    if not isinstance(cfg, dict) or "analysis" not in cfg or "tolerances" not in cfg:
        raise ValueError(f"{p}: a claims config needs 'analysis' and 'tolerances' sections")
    return cfg


# --------------------------------------------------------------------------- run data
@dataclass
class RunData:
    """One run of the profile: manifest metadata plus its summary (analysis.summarise)."""
    name: str
    group: str
    sigma_kPa: float
    q0_MPa: float | None
    seed: int
    s: dict
    kind: str = "main"

    @property
    def key(self) -> str:
        """Label of the (group, axial stress) slot, the same for every seed of it: numbers
        are keyed by it so that their seed spread lines up."""
        return f"{self.group}_s{self.sigma_kPa:g}"

    @property
    def strength(self) -> float:
        """q0 [MPa] for ordering; unbreakable particles are infinitely strong."""
        return math.inf if self.q0_MPa is None else float(self.q0_MPa)

    @property
    def breakable(self) -> bool:
        return self.q0_MPa is not None

    @property
    def curve_u(self) -> np.ndarray:
        return np.asarray(self.s["curves"]["shear_displacement_m"], dtype=float)

    @property
    def total_displacement(self) -> float:
        """Shear displacement reached [m]."""
        return float(self.curve_u[-1])

    @property
    def events(self) -> int:
        return int(self.s["crushing"]["events"])

    @property
    def onset(self) -> float | None:
        return self.s["crushing"]["onset_displacement_m"]

    def snapshot_near(self, fraction: float, tol: float = 0.025) -> dict | None:
        """The snapshot whose displacement/box width is nearest `fraction` (within tol)."""
        best = None
        for sn in self.s.get("snapshots", []):
            d = abs(sn["displacement_fraction"] - fraction)
            if d <= tol and (best is None or d < best[0]):
                best = (d, sn)
        return best[1] if best else None


class RunSet(dict):
    """(group, sigma_kPa) -> RunData."""

    def at_sigma(self, sigma: float, breakable_only: bool = False) -> list[RunData]:
        """Runs at one axial stress, weakest first (unbreakable last)."""
        out = [r for (g, s), r in self.items() if s == sigma and (r.breakable or not breakable_only)]
        return sorted(out, key=lambda r: r.strength)

    def of_group(self, group: str) -> list[RunData]:
        return sorted([r for (g, s), r in self.items() if g == group], key=lambda r: r.sigma_kPa)

    def sigmas(self) -> list[float]:
        return sorted({s for (g, s) in self})

    def groups(self, breakable_only: bool = False) -> list[str]:
        rs = sorted(self.values(), key=lambda r: r.strength)
        out = []
        for r in rs:
            if r.group not in out and (r.breakable or not breakable_only):
                out.append(r.group)
        return out

    def get_run(self, group: str, sigma: float) -> RunData | None:
        return self.get((group, float(sigma)))


class NotEvaluable(Exception):
    """The profile lacks the runs or snapshots a claim needs."""


# ------------------------------------------------------------------------ order checks
def order_violations(items: list[tuple[float, float | None, str]], increasing: bool,
                     atol: float = 0.0, rtol: float = 0.0) -> list[str]:
    """Pairwise check that value follows key: for every pair with key_i < key_j the value
    must not go against the trend by more than atol + rtol·max(|v_i|, |v_j|). A value of
    None stands for +inf (e.g. "never happened"). A claimed trend must also be seen: if no
    pair moves the claimed way by more than that tolerance (every value tied, e.g. every
    crushing onset at the first step), that is a violation too. Returns the violations as text."""
    out, follows, compared = [], False, 0
    for (ki, vi, li), (kj, vj, lj) in itertools.permutations(items, 2):
        if not ki < kj:
            continue
        a = math.inf if vi is None else vi
        b = math.inf if vj is None else vj
        if math.isinf(a) and math.isinf(b):
            continue
        compared += 1
        tol = atol + rtol * max(abs(a), abs(b)) if not (math.isinf(a) or math.isinf(b)) else atol
        bad = (b < a - tol) if increasing else (b > a + tol)
        follows = follows or ((b > a + tol) if increasing else (b < a - tol))
        if bad:
            out.append(f"{li} → {lj}: {_fmt(vi)} → {_fmt(vj)}")
    if compared and not out and not follows:
        vals = ", ".join(f"{l} {_fmt(v)}" for _, v, l in sorted(items, key=lambda t: t[0]))
        out.append(f"no trend, every value within the tolerance of the others ({vals})")
    return out


def _fmt(v) -> str:
    if v is None:
        return "none"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


@dataclass
class Part:
    """One checkable statement inside a claim."""
    name: str
    verdict: str
    detail: str


@dataclass
class Verdict:
    id: str
    verdict: str
    reason: str
    numbers: dict = field(default_factory=dict)
    parts: list[Part] = field(default_factory=list)
    runs: list[str] = field(default_factory=list)


def combine(parts: list[Part]) -> str:
    """A failing part fails the claim (a finding even if another part cannot be checked);
    otherwise any unevaluable part makes it not evaluable."""
    vs = [p.verdict for p in parts]
    if "fail" in vs:
        return "fail"
    if "not evaluable" in vs or not vs:
        return "not evaluable"
    return "pass"


def part_from(name: str, violations: list[str] | None, ok_text: str, checked: int = 1) -> Part:
    if violations is None or checked == 0:
        return Part(name, "not evaluable", "no runs to compare")
    if violations:
        return Part(name, "fail", "; ".join(violations))
    return Part(name, "pass", ok_text)


def _mm(x):
    return None if x is None else x * 1e3


# ------------------------------------------------------------------------------ claims
def c1(rs: RunSet, cfg: dict) -> Verdict:
    br = [r for r in rs.values() if r.breakable]
    if not br:
        raise NotEvaluable("no breakable runs")
    rtol = cfg["tolerances"]["rel_order"]
    rows, grows = {}, []
    for r in br:
        u = r.curve_u
        tot = np.asarray(r.s["curves"]["crush_events_total"])
        mid = int(tot[np.searchsorted(u, u[-1] / 2, side="right") - 1])
        rows[r.key] = {"events_half": mid, "events_end": int(tot[-1])}
        if tot[-1] == 0 or tot[-1] <= mid:
            grows.append(f"{r.name}: {mid} events at half the displacement, {int(tot[-1])} at the end")
    p1 = part_from("grows with displacement", grows, "every breakable run has more crush events at "
                   "the end than at half the shear displacement")
    viol, checked = [], 0
    for g in rs.groups(breakable_only=True):
        runs = rs.of_group(g)
        if len(runs) >= 2:
            checked += 1
            viol += order_violations([(r.sigma_kPa, r.events, r.name) for r in runs], True, 0, rtol)
    p2 = part_from("grows with axial stress", viol, "crush events rise with axial stress in every group", checked)
    return Verdict("C1", combine([p1, p2]), "", {"runs": rows}, [p1, p2], [r.name for r in br])


def c2(rs: RunSet, cfg: dict) -> Verdict:
    rtol = cfg["tolerances"]["rel_order"]
    viol, checked, nums, used = [], 0, {}, []
    for s in rs.sigmas():
        runs = rs.at_sigma(s, breakable_only=True)
        if len(runs) < 2:
            continue
        checked += 1
        used += [r.name for r in runs]
        nums[f"{s:g} kPa"] = {r.group: r.events for r in runs}
        viol += order_violations([(r.strength, r.events, r.name) for r in runs], False, 0, rtol)
    if not checked:
        raise NotEvaluable("no axial stress with two breakable groups")
    p = part_from("falls as q0 rises", viol, "crush events fall as q0 rises at every axial stress", checked)
    return Verdict("C2", p.verdict, "", {"events": nums}, [p], used)


def c3(rs: RunSet, cfg: dict) -> Verdict:
    c = cfg["C3"]
    runs = [r for g in c["groups"] for r in rs.of_group(g)]
    if not runs:
        raise NotEvaluable(f"no runs of {', '.join(c['groups'])}")
    nums = {r.key: 1 - r.s["crushing"]["crushed_fraction"] for r in runs}
    viol = [f"{n}: {v:.1%} uncrushed" for n, v in nums.items() if not v > c["uncrushed_min"]]
    p = part_from(f"more than {c['uncrushed_min']:.0%} uncrushed", viol,
                  f"every run of {', '.join(c['groups'])} keeps more than {c['uncrushed_min']:.0%} uncrushed")
    return Verdict("C3", p.verdict, "", {"uncrushed_fraction": nums}, [p], list(nums))


def c4(rs: RunSet, cfg: dict) -> Verdict:
    c = cfg["C4"]
    about = cfg["tolerances"]["about_rel"]
    r = rs.get_run(c["group"], c["sigma_kPa"])
    if r is None:
        raise NotEvaluable(f"no run {c['group']} at {c['sigma_kPa']} kPa")
    cr = r.s["crushing"]
    lo, hi = c["twice_about"] * (1 - about), c["twice_about"] * (1 + about)
    nums = {"crushed_fraction": cr["crushed_fraction"], "crushed_twice_fraction": cr["crushed_twice_fraction"],
            "twice_range": [lo, hi]}
    parts = [Part("almost all crushed", "pass" if cr["crushed_fraction"] >= c["crushed_min"] else "fail",
                  f"{cr['crushed_fraction']:.1%} of the originals crushed (≥ {c['crushed_min']:.0%} needed)")]
    used = [r.name]
    if cr.get("children_can_crush") is False:
        # the profile's d_lim is above the children's size (a declared cascade stop)
        why = "the profile's d_lim keeps the children from crushing, so nothing can crush twice"
        parts += [Part("about 20 % crushed twice", "not evaluable", why),
                  Part("more secondary crushing at higher stress", "not evaluable", why)]
        return Verdict("C4", combine(parts), "", nums, parts, used)
    parts.append(Part("about 20 % crushed twice",
                      "pass" if lo <= cr["crushed_twice_fraction"] <= hi else "fail",
                      f"{cr['crushed_twice_fraction']:.1%} crushed twice ({lo:.0%}–{hi:.0%} needed)"))
    r3 = rs.get_run(c["group"], c["sigma_more_kPa"])
    if r3 is None:
        parts.append(Part("more secondary crushing at higher stress", "not evaluable",
                          f"no run {c['group']} at {c['sigma_more_kPa']} kPa"))
    else:
        t3 = r3.s["crushing"]["crushed_twice_fraction"]
        nums["crushed_twice_fraction_more"] = t3
        used.append(r3.name)
        parts.append(Part("more secondary crushing at higher stress",
                          "pass" if t3 > cr["crushed_twice_fraction"] else "fail",
                          f"crushed twice {cr['crushed_twice_fraction']:.1%} at {c['sigma_kPa']} kPa, "
                          f"{t3:.1%} at {c['sigma_more_kPa']} kPa"))
    return Verdict("C4", combine(parts), "", nums, parts, used)


def tension(rs: RunSet, cfg: dict) -> list[dict]:
    """SPEC §4 note: what the crushed fraction of the weakest group implies, by Weibull
    survival, for the stronger groups at the same axial stress had their stress histories
    been the same; against the measured fractions."""
    c = cfg["C4"]
    out = []
    for s in rs.sigmas():
        ref = rs.get_run(c["group"], s)
        if ref is None:
            continue
        f_ref = ref.s["crushing"]["crushed_fraction"]
        m = ref.s.get("weibull_modulus") or 3.3
        for g in c["tension_groups"]:
            r = rs.get_run(g, s)
            if r is None:
                continue
            b = metrics.expected_crushed_fraction_bounds(f_ref, ref.q0_MPa, r.q0_MPa, m)
            meas = r.s["crushing"]["crushed_fraction"]
            out.append({"sigma_kPa": s, "group": g, "reference": ref.group, "reference_fraction": f_ref,
                        "k": b["k"], "linear_bound": b["linear"], "jensen_bound": b["jensen"],
                        "measured": meas, "below_bound": meas < b["jensen"]})
    return out


def c5(rs: RunSet, cfg: dict) -> Verdict:
    c, t = cfg["C5"], cfg["tolerances"]
    win = cfg["analysis"]["smooth_mm"] * 1e-3
    parts_a, parts_b, parts_c, nums, used = [], [], [], {}, []
    checked = 0
    for s in rs.sigmas():
        ref = rs.get_run(UNBREAKABLE, s)
        runs = rs.at_sigma(s, breakable_only=True)
        if ref is None or not runs:
            continue
        checked += 1
        used += [ref.name] + [r.name for r in runs]
        D = ref.total_displacement
        rows = {}
        for r in runs:
            sep = metrics.separation_displacement(
                ref.curve_u, ref.s["curves"]["shear_stress_Pa"], r.curve_u, r.s["curves"]["shear_stress_Pa"],
                c["overlap_tol_ratio"] * s * 1e3, win, c["persist_mm"] * 1e-3)
            rows[r.group] = {"separation_mm": _mm(sep), "onset_mm": _mm(r.onset)}
            if sep is not None and sep < c["early_fraction"] * D:
                parts_a.append(f"{r.name} leaves the unbreakable curve at {sep * 1e3:.2f} mm")
            if sep is not None:
                if r.onset is None or abs(sep - r.onset) > t["close_fraction_of_displacement"] * D:
                    parts_b.append(f"{r.name}: separation {sep * 1e3:.2f} mm, crushing onset "
                                   f"{_fmt(_mm(r.onset))} mm")
        if all(v["separation_mm"] is None for v in rows.values()):
            parts_b.append(f"{s:g} kPa: no breakable curve separates from the unbreakable one")
        parts_c += order_violations([(r.strength, rows[r.group]["separation_mm"], r.name) for r in runs],
                                    True, t["displacement_abs_mm"])
        nums[f"{s:g} kPa"] = rows
    if not checked:
        raise NotEvaluable("no axial stress with an unbreakable and a breakable run")
    parts = [part_from("coincide early", parts_a, f"no curve separates in the first {c['early_fraction']:.0%} of the shear"),
             part_from("separate where crushing starts", parts_b, "each separation lies within "
                       f"{t['close_fraction_of_displacement']:.0%} of the displacement of the crushing onset"),
             part_from("weaker separate earlier", parts_c, "separation displacement rises with q0")]
    return Verdict("C5", combine(parts), "", {"separation": nums}, parts, used)


def _peak_order(rs: RunSet, cfg: dict):
    rtol = cfg["tolerances"]["rel_order"]
    viol, nums, used, checked = [], {}, [], 0
    for s in rs.sigmas():
        runs = rs.at_sigma(s)
        if len(runs) < 2 or not any(r.breakable for r in runs):
            continue
        checked += 1
        used += [r.name for r in runs]
        nums[f"{s:g} kPa"] = {r.group: r.s["peak"]["tau_Pa"] for r in runs}
        viol += order_violations([(r.strength, r.s["peak"]["tau_Pa"], r.name) for r in runs], True, 0, rtol)
    return viol, nums, used, checked


def c6(rs: RunSet, cfg: dict) -> Verdict:
    viol, nums, used, checked = _peak_order(rs, cfg)
    if not checked:
        raise NotEvaluable("no axial stress with two groups, one of them breakable")
    p = part_from("peak falls with q0", viol, "peak shear stress rises with q0 (unbreakable highest) at every axial stress")
    return Verdict("C6", p.verdict, "", {"peak_tau_Pa": nums}, [p], used)


def c7(rs: RunSet, cfg: dict) -> Verdict:
    close = cfg["tolerances"]["close_fraction_of_displacement"]
    runs = [r for r in rs.values() if r.breakable and r.onset is not None]
    if not runs:
        raise NotEvaluable("no breakable run with a crush event")
    nums, viol = {}, []
    for r in runs:
        up = r.s["peak"]["displacement_m"]
        nums[r.key] = {"onset_mm": r.onset * 1e3, "peak_mm": up * 1e3, "gap_mm": (r.onset - up) * 1e3}
        # Context, not the verdict: how many crushes came at the first step of shear
        # (already above their strength) and when the next one came.
        first = r.s["crushing"].get("first_step_events")
        later = r.s["crushing"].get("later_onset_displacement_m")
        if first is not None:
            nums[r.key].update(first_step_events=first, later_onset_mm=_mm(later))
        if abs(r.onset - up) > close * r.total_displacement:
            ctx = (f" ({first} at the first step, the next at {_fmt(_mm(later))} mm)"
                   if first and r.onset == 0 else "")
            viol.append(f"{r.name}: onset {r.onset * 1e3:.2f} mm{ctx}, peak {up * 1e3:.2f} mm")
    p = part_from("onset close to peak", viol, f"every onset within {close:.0%} of the displacement of its peak")
    return Verdict("C7", p.verdict, "", {"runs": nums}, [p], [r.name for r in runs])


def c8(rs: RunSet, cfg: dict) -> Verdict:
    atol = cfg["tolerances"]["displacement_abs_mm"]
    viol, nums, used, checked = [], {}, [], 0
    for g in rs.groups(breakable_only=True):
        runs = rs.of_group(g)
        if len(runs) < 2 or all(r.onset is None for r in runs):
            continue
        checked += 1
        used += [r.name for r in runs]
        nums[g] = {f"{r.sigma_kPa:g} kPa": _mm(r.onset) for r in runs}
        viol += order_violations([(r.sigma_kPa, _mm(r.onset), r.name) for r in runs], False, atol)
    if not checked:
        raise NotEvaluable("no breakable group with crushing at two axial stresses")
    p = part_from("onset earlier at higher stress", viol, "crushing onset falls as the axial stress rises in every group")
    return Verdict("C8", p.verdict, "", {"onset_mm": nums}, [p], used)


def envelopes(rs: RunSet) -> dict:
    """Envelope fit (metrics.envelope_fit) per group with at least 3 axial stresses."""
    out = {}
    for g in rs.groups():
        runs = rs.of_group(g)
        if len(runs) >= 3:
            out[g] = metrics.envelope_fit([r.s["axial_stress_Pa"] for r in runs],
                                          [r.s["peak"]["tau_Pa"] for r in runs])
            out[g]["strength"] = runs[0].strength
    return out


def c9(rs: RunSet, cfg: dict) -> Verdict:
    c = cfg["C9"]
    env = envelopes(rs)
    br = [g for g in env if g != UNBREAKABLE]
    if UNBREAKABLE not in env or not br:
        raise NotEvaluable("needs the unbreakable group and a breakable one, each at ≥ 3 axial stresses")
    lin = env[UNBREAKABLE]["rel_rms_residual"]
    weakest = min(br, key=lambda g: env[g]["strength"])
    parts = [Part("unbreakable linear", "pass" if lin <= c["linear_max_rel_rms"] else "fail",
                  f"linear-fit RMS residual {lin:.2%} of mean peak (≤ {c['linear_max_rel_rms']:.0%})"),
             Part("breakable nonlinear", "pass" if env[weakest]["rel_rms_residual"] > c["linear_max_rel_rms"] else "fail",
                  f"{weakest}: residual {env[weakest]['rel_rms_residual']:.2%} (> {c['linear_max_rel_rms']:.0%})")]
    viol = order_violations([(e["strength"], e["rel_rms_residual"], g) for g, e in env.items()], False,
                            c["order_abs"])
    parts.append(part_from("more nonlinear for smaller q0", viol, "the residual grows as q0 falls"))
    nums = {g: {k: e[k] for k in ("friction_angle_deg", "cohesion_Pa", "r2", "rel_rms_residual", "quad_curvature")}
            for g, e in env.items()}
    return Verdict("C9", combine(parts), "", {"envelopes": nums}, parts,
                   [r.name for g in env for r in rs.of_group(g)])


def c10(rs: RunSet, cfg: dict) -> Verdict:
    if not rs:
        raise NotEvaluable("no runs")
    atol = cfg["tolerances"]["height_abs_mm"]
    final = {r.key: r.s["height_change"]["final_m"] * 1e3 for r in rs.values()}
    pa = part_from("all contract", [f"{n}: {v:+.2f} mm" for n, v in final.items() if not v < 0],
                   "every specimen ends lower than it started")
    vq, vs, nq, ns = [], [], 0, 0
    for s in rs.sigmas():
        runs = rs.at_sigma(s)
        if len(runs) >= 2:
            nq += 1
            vq += order_violations([(r.strength, -final[r.key], r.name) for r in runs], False, atol)
    for g in rs.groups():
        runs = rs.of_group(g)
        if len(runs) >= 2:
            ns += 1
            vs += order_violations([(r.sigma_kPa, -final[r.key], r.name) for r in runs], True, atol)
    parts = [pa, part_from("more for smaller q0", vq, "contraction grows as q0 falls", nq),
             part_from("more for larger stress", vs, "contraction grows with axial stress", ns)]
    return Verdict("C10", combine(parts), "", {"final_height_change_mm": final}, parts,
                   [r.name for r in rs.values()])


def c11(rs: RunSet, cfg: dict) -> Verdict:
    c = cfg["C11"]
    about = cfg["tolerances"]["about_rel"]
    nums, parts, used = {}, [], []
    sim = rs.of_group(c["similar_group"])
    if len(sim) >= 2:
        h = np.array([r.s["height_change"]["final_m"] * 1e3 for r in sim])
        spread, mean = float(np.ptp(h)), float(np.mean(np.abs(h)))
        nums[c["similar_group"]] = {"final_mm": h.tolist(), "spread_mm": spread, "mean_abs_mm": mean}
        used += [r.name for r in sim]
        parts.append(Part("similar at the strongest", "pass" if spread <= c["similar_max_rel_spread"] * mean else "fail",
                          f"{c['similar_group']}: spread {spread:.2f} mm of mean |Δh| {mean:.2f} mm "
                          f"(≤ {c['similar_max_rel_spread']:.0%} needed; paper: heights similar, 7.2 mm)"))
    else:
        parts.append(Part("similar at the strongest", "not evaluable", f"{c['similar_group']} at < 2 axial stresses"))
    wk = rs.of_group(c["spread_group"])
    if len(wk) >= 2:
        h = np.array([r.s["height_change"]["final_m"] * 1e3 for r in wk])
        spread = float(np.ptp(h))
        lo, hi = c["spread_mm"] * (1 - about), c["spread_mm"] * (1 + about)
        nums[c["spread_group"]] = {"final_mm": h.tolist(), "spread_mm": spread, "range_mm": [lo, hi]}
        used += [r.name for r in wk]
        parts.append(Part("spread at the weakest", "pass" if lo <= spread <= hi else "fail",
                          f"{c['spread_group']}: spread {spread:.2f} mm ({lo:.2f}–{hi:.2f} mm needed)"))
    else:
        parts.append(Part("spread at the weakest", "not evaluable", f"{c['spread_group']} at < 2 axial stresses"))
    return Verdict("C11", combine(parts), "", nums, parts, used)


def _aniso(sn: dict | None, force: str, plane: str) -> float | None:
    if sn is None:
        return None
    fit = sn["anisotropy"].get(force, {}).get(plane)
    return None if fit is None else fit["a"]


def c12(rs: RunSet, cfg: dict) -> Verdict:
    c, t = cfg["C12"], cfg["tolerances"]
    roses = [tuple(x) for x in c["roses"]]
    first = {r.name: r.snapshot_near(0.0) for r in rs.values()}
    last = {r.name: r.snapshot_near(0.2) for r in rs.values()}
    with_both = [r for r in rs.values() if first[r.name] and last[r.name]]
    if not with_both:
        raise NotEvaluable("no run with snapshots at 0 % and 20 % displacement")
    nums, va = {}, []
    for r in with_both:
        nums[r.key] = {f"{f}_{p}": [_aniso(first[r.name], f, p), _aniso(last[r.name], f, p)] for f, p in roses}
        for k, (a0, a1) in nums[r.key].items():
            if a0 is not None and a1 is not None and not a1 < a0:
                va.append(f"{r.name} {k}: a {a0:.3f} → {a1:.3f}")
    pa = part_from("anisotropy falls during shear", va, "a is lower at 20 % than at 0 % in every run and rose")
    vb, vc, nb, nc = [], [], 0, 0
    for s in rs.sigmas():
        runs = [r for r in rs.at_sigma(s) if last[r.name]]
        if len(runs) >= 2 and len({r.events for r in runs}) >= 2:
            nb += 1
            for f, p in roses:
                vb += [f"{f} {p}: {v}" for v in order_violations(
                    [(r.events, _aniso(last[r.name], f, p), r.name) for r in runs], False, t["anisotropy_abs"])]
        runs0 = [r for r in rs.at_sigma(s) if first[r.name]]
        if len(runs0) >= 2:
            nc += 1
            ref = runs0[-1]
            for r in runs0[:-1]:
                for f, p in roses:
                    fa, fb = first[ref.name]["anisotropy"][f][p], first[r.name]["anisotropy"][f][p]
                    if fa is None or fb is None:
                        continue
                    if (abs(fb["f0_N"] - fa["f0_N"]) > c["identical_f0_rel"] * abs(fa["f0_N"])
                            or abs(fb["a"] - fa["a"]) > c["identical_a_abs"]):
                        vc.append(f"{r.name} vs {ref.name} {f} {p}: f0 {fb['f0_N']:.4g} vs {fa['f0_N']:.4g} N, "
                                  f"a {fb['a']:.3f} vs {fa['a']:.3f}")
    parts = [pa, part_from("lower with more crushing", vb, "at 20 % a falls as crush events rise", nb),
             part_from("identical at 0 %", vc, "the 0 % fabric is the same for every group", nc)]
    return Verdict("C12", combine(parts), "", {"anisotropy_0_20": nums}, parts, [r.name for r in with_both])


def c13(rs: RunSet, cfg: dict) -> Verdict:
    rtol = cfg["tolerances"]["rel_order"]
    viol, nums, used, checked = [], {}, [], 0
    for frac in cfg["C13"]["snapshot_fractions"]:
        for s in rs.sigmas():
            runs = [(r, r.snapshot_near(frac)) for r in rs.at_sigma(s)]
            runs = [(r, sn) for r, sn in runs if sn and sn["mean_normal_force_N"] is not None]
            if len(runs) < 2:
                continue
            checked += 1
            used += [r.name for r, _ in runs]
            nums[f"{s:g} kPa, {frac:.0%}"] = {r.group: sn["mean_normal_force_N"] for r, sn in runs}
            viol += [f"{frac:.0%}: {v}" for v in order_violations(
                [(r.strength, sn["mean_normal_force_N"], r.name) for r, sn in runs], True, 0, rtol)]
    if not checked:
        raise NotEvaluable("no axial stress with two groups having snapshots after crushing")
    p = part_from("forces larger for stronger particles", viol, "mean normal contact force rises with q0")
    return Verdict("C13", p.verdict, "", {"mean_normal_force_N": nums}, [p], sorted(set(used)))


def c14(rs: RunSet, cfg: dict) -> Verdict:
    c = cfg["C14"]
    runs = [r for s in c["sigma_kPa"] if (r := rs.get_run(c["group"], s)) is not None]
    if not runs:
        raise NotEvaluable(f"no run of {c['group']} at {c['sigma_kPa']} kPa")
    n = sum(r.s["crush_spatial"]["events"] for r in runs)
    nums = {r.key: {k: r.s["crush_spatial"][k] for k in
                     ("events", "diagonal", "shear_plane", "either", "uniform_either", "enrichment_either")}
            for r in runs}
    if n < c["min_events"]:
        raise NotEvaluable(f"{n} crush events in {', '.join(nums)} (< {c['min_events']})")
    obs = sum(r.s["crush_spatial"]["either"] * r.s["crush_spatial"]["events"] for r in runs
              if r.s["crush_spatial"]["events"]) / n
    uni = sum(r.s["crush_spatial"]["uniform_either"] * r.s["crush_spatial"]["events"] for r in runs
              if r.s["crush_spatial"]["events"]) / n
    nums["pooled"] = {"events": n, "either": obs, "uniform_either": uni, "enrichment_either": obs / uni}
    p = Part("mainly along diagonals and shear plane", "pass" if obs > c["majority"] else "fail",
             f"{obs:.1%} of {n} events within the bands (uniform spreading: {uni:.1%}; "
             f"enrichment {obs / uni:.2f}; > {c['majority']:.0%} needed)")
    return Verdict("C14", p.verdict, "", nums, [p], [r.name for r in runs])


@dataclass
class Claim:
    id: str
    section: str
    spec: str
    words: str
    figures: tuple[str, ...]
    evaluate: Callable[[RunSet, dict], Verdict]


CLAIMS = [
    Claim("C1", "3.1", "Crushed count grows with shear displacement and with axial stress",
          "the number of crushed particles increased with the increase of the shear displacement and axial "
          "pressure", ("fig09_size_classes", "fig07_crushed_3d"), c1),
    Claim("C2", "3.1", "Crushed count falls as q0 rises",
          "After shearing under the same axial stress, the larger value of q0 was, the smaller number of "
          "particles crushed.", ("fig09_size_classes",), c2),
    Claim("C3", "3.1", "q0 > 4.5 MPa: more than 90 % of the particles uncrushed",
          "When q0 was larger than 4.5 MPa, more than 90% of the particles were uncrushed.",
          ("fig09_size_classes",), c3),
    Claim("C4", "3.1", "q0 = 3.0 MPa at 250 kPa: almost all particles crushed, about 20 % crushed twice; "
          "more secondary crushing at 300 kPa",
          "While q0 was equal to 3.0 MPa, almost all the particles were crushed when shearing under an axial "
          "pressure of 250 kPa. Besides, approximately 20% of the particles were crushed twice in this case. "
          "When sheared under the axial stress was 300 kPa, the number of particles that underwent secondary "
          "crushing increased.", ("fig09_size_classes",), c4),
    Claim("C5", "3.2", "Curves of one axial stress coincide early and separate where crushing starts; weaker "
          "particles separate earlier",
          "for a certain axial stress shearing, the curves overlapped in the early stage of shearing, and then "
          "separated. This separation point implied particles began to crush. Besides, the smaller the "
          "characteristic strength was, the earlier the separation point was observed",
          ("fig10_shear_stress",), c5),
    Claim("C6", "3.2", "Peak shear strength is lower for smaller q0",
          "the smaller the characteristic strength was, the earlier the separation point was observed, and the "
          "smaller the peak strength was.", ("fig10_shear_stress", "fig11_envelopes"), c6),
    Claim("C7", "3.2", "The displacement at which crushing starts is close to the displacement at peak shear stress",
          "the shear displacement at particle crushing was close to the shear displacement at the peak shear "
          "stress.", ("fig10_shear_stress",), c7),
    Claim("C8", "3.2", "Crushing starts earlier as the axial stress rises",
          "the shear displacement at particles started to crush decreased as the axial stress increased",
          ("fig10_shear_stress",), c8),
    Claim("C9", "3.3", "The envelope is linear for unbreakable particles and increasingly nonlinear as q0 falls",
          "When particles were unable to crush, the strength envelope showed as a straight line. For crushable "
          "particles, an obvious nonlinear relationship was observed between the axial stress and shear "
          "strength, which became more serious for particles with a smaller value of characteristic strength.",
          ("fig11_envelopes",), c9),
    Claim("C10", "3.4", "All specimens contract; more for smaller q0 and for larger axial stress",
          "All the specimens exhibited shear shrinkage [...] a larger amount of volumetric shrinkage was observed "
          "for specimens with smaller particle characteristic strength. For particles with the same "
          "characteristic strength, the larger the axial stress was, the more obvious volumetric shrinkage was.",
          ("fig12_height_change",), c10),
    Claim("C11", "3.4", "q0 = 5.5 MPa: final height change similar across axial stresses; q0 = 3.0 MPa: spread up "
          "to about 6.5 mm",
          "For shearing on the particles with the largest characteristic strength (q0=5.5 MPa), the specimen "
          "height after shearing under different axial stress was similar to 7.2 mm. While, for shearing on the "
          "particles with the smallest characteristic strength (q0=3.0 MPa), the maximum height difference "
          "between different tests was 6.5 mm.", ("fig12_height_change",), c11),
    Claim("C12", "3.5", "Contact force anisotropy falls during shear and is lower with more crushing; identical "
          "fabric at 0 % for all groups",
          "In the initial stage of the shear test, there was no particle crushing, and the contact force fabric "
          "of the particles with different strengths was the same. [...] As the shear test progressed, the "
          "anisotropy of the contact forces decreased. [...] particle crushing not only reduced the contact "
          "forces value but also reduced the anisotropy of the contact forces.",
          ("fig13_rose_vertical", "fig14_rose_horizontal"), c12),
    Claim("C13", "3.5", "Contact forces are larger for stronger particles",
          "Comparing particles with different strengths, the higher the particle strength was, the larger the "
          "contact force was", ("fig13_rose_vertical", "fig14_rose_horizontal"), c13),
    Claim("C14", "3.1", "Crushed particles lie mainly along the box diagonal and the shear plane",
          "particle crushing was mainly along the diagonal of the shear box. [...] these crushed particles were "
          "mainly located along the diagonal line and the shear surface (Fig. 8(b)).",
          ("fig07_crushed_3d", "fig08_crushed_section"), c14),
]


def evaluate(claim: Claim, rs: RunSet, cfg: dict) -> Verdict:
    """One claim on one RunSet; missing data becomes 'not evaluable' with the reason."""
    try:
        v = claim.evaluate(rs, cfg)
    except NotEvaluable as e:
        return Verdict(claim.id, "not evaluable", str(e))
    if not v.reason:
        v.reason = "; ".join(f"{p.name}: {p.verdict} ({p.detail})" for p in v.parts)
    return v


# ------------------------------------------------------------------- seeds and variants
def variants(runs: list[RunData]) -> dict[str, RunSet]:
    """RunSets to evaluate: 'main' (kind main), plus one per seed of the seed runs, in which
    the seed's runs replace the main run of the same (group, axial stress)."""
    main = RunSet({(r.group, r.sigma_kPa): r for r in runs if r.kind == "main"})
    out = {"main": main}
    for seed in sorted({r.seed for r in runs if r.kind == "seed"}):
        v = RunSet(main)
        for r in runs:
            if r.kind == "seed" and r.seed == seed:
                v[(r.group, r.sigma_kPa)] = r
        out[f"seed {seed}"] = v
    return out


def _leaves(d, prefix=""):
    """Flattens nested numbers into {path: float} (the numbers whose seed spread is shown)."""
    if isinstance(d, dict):
        for k, v in d.items():
            yield from _leaves(v, f"{prefix}/{k}" if prefix else str(k))
    elif isinstance(d, (list, tuple)):
        for i, v in enumerate(d):
            yield from _leaves(v, f"{prefix}[{i}]")
    elif isinstance(d, (int, float)) and not isinstance(d, bool) and math.isfinite(d):
        yield prefix, float(d)


def check(runs: list[RunData], cfg: dict) -> dict:
    """Every claim on every variant; the 'main' verdict plus seed scatter where seeds exist."""
    vs = variants(runs)
    out = []
    for claim in CLAIMS:
        per = {name: evaluate(claim, rs, cfg) for name, rs in vs.items()}
        main = per["main"]
        entry = {"id": claim.id, "section": claim.section, "claim": claim.spec, "paper_words": claim.words,
                 "figures": list(claim.figures), "verdict": main.verdict, "reason": main.reason,
                 "parts": [vars(p) for p in main.parts], "numbers": main.numbers, "runs": main.runs}
        if len(per) > 1:
            spread = {}
            for name, v in per.items():
                for path, x in _leaves(v.numbers):
                    spread.setdefault(path, []).append(x)
            verdicts = {n: v.verdict for n, v in per.items()}
            evaluated = {v for v in verdicts.values() if v != "not evaluable"}
            entry["seed_scatter"] = {
                "verdicts": verdicts, "flips": len(evaluated) > 1,
                "spread": {p: {"min": min(x), "max": max(x), "n": len(x)}
                           for p, x in spread.items() if len(x) > 1 and max(x) > min(x)}}
        out.append(entry)
    failed = run_check_failures(runs, cfg)
    for entry in out:
        entry["runs_failing_checks"] = sorted(set(entry["runs"]) & set(failed))
    counts = {v: sum(1 for e in out if e["verdict"] == v) for v in VERDICTS}
    return {"claims": out, "counts": counts, "tension": tension(vs["main"], cfg),
            "variants": list(vs), "run_checks": {"failed": failed, **cfg.get("run_checks", {})}}


def run_check_failures(runs: list[RunData], cfg: dict) -> dict[str, str]:
    """Runs that did not test what they claim to (config/claims.yaml `run_checks`): the
    servo's mean relative deviation from the axial stress above the bound. name → why."""
    limit = cfg.get("run_checks", {}).get("servo_mean_abs_deviation_max")
    out = {}
    if limit is None:
        return out
    for r in runs:
        dev = (r.s.get("servo") or {}).get("mean_abs_deviation")
        if dev is not None and dev > limit:
            out[r.name] = f"servo mean deviation {dev:.1%} of the axial stress (> {limit:.0%})"
    return out


# -------------------------------------------------------------------------------- I/O
def resolve(path_text: str) -> Path:
    """Manifest paths are relative to the repository root (docs/pipeline.md)."""
    p = Path(path_text)
    return p if p.is_absolute() else REPO / p


def load_runs(manifest: dict, where: str) -> tuple[list[RunData], list[str]]:
    """RunData of the manifest's main and seed runs with a readable summary; the others
    are listed as problems (their claims become not evaluable, never invented)."""
    runs, problems = [], []
    for i, r in enumerate(manifest.get("runs", [])):
        if r.get("kind", "main") not in ("main", "seed"):
            continue
        try:
            name, path = r["name"], r["summary"]
            s = json.loads(resolve(path).read_text(encoding="utf-8"))
        except KeyError as e:
            problems.append(f"{where}: runs[{i}] lacks {e}")
            continue
        except (OSError, ValueError) as e:
            problems.append(f"{where}: runs[{i}] ({r.get('name')}): summary {r.get('summary')}: {e}")
            continue
        runs.append(RunData(name=name, group=r["group"], sigma_kPa=float(r["sigma_kPa"]),
                            q0_MPa=r.get("q0_MPa"), seed=int(r.get("seed", 0)), s=s,
                            kind=r.get("kind", "main")))
    return runs, problems


def render_md(report: dict, profile: str, commit: str) -> str:
    L = [f"# Claims of the paper, checked on profile `{profile}`", "",
         f"Commit `{commit}`. Verdicts: " + ", ".join(f"{n} {v}" for v, n in report["counts"].items())
         + ". Definitions and thresholds: docs/claims.md, config/claims.yaml.", ""]
    if report.get("problems"):
        L += ["**Inputs missing:** " + "; ".join(report["problems"]), ""]
    failed = report.get("run_checks", {}).get("failed", {})
    if failed:
        L += ["**Runs that failed the run checks** (config/claims.yaml `run_checks`; verdicts "
              "that use them are marked †): " + "; ".join(f"{n}: {w}" for n, w in failed.items()), ""]
    L += ["| claim | verdict | measured | figure |", "|---|---|---|---|"]
    for e in report["claims"]:
        flip = " (flips between seeds)" if e.get("seed_scatter", {}).get("flips") else ""
        flip += " †" if e.get("runs_failing_checks") else ""
        reason = e["reason"].replace("|", "/").replace("\n", " ")
        L.append(f"| {e['id']}: {e['claim']} | **{e['verdict']}**{flip} | {reason} | "
                 + ", ".join(e["figures"]) + " |")
    L += [""]
    for e in report["claims"]:
        L += [f"## {e['id']} — {e['verdict']}", "", f"> {e['paper_words']} (paper §{e['section']})", ""]
        for p in e["parts"]:
            L.append(f"- {p['name']}: **{p['verdict']}** — {p['detail']}")
        if not e["parts"]:
            L.append(f"- {e['reason']}")
        if e.get("runs_failing_checks"):
            L.append("- † uses runs that failed the run checks: " + ", ".join(e["runs_failing_checks"]))
        sc = e.get("seed_scatter")
        if sc:
            L.append(f"- seeds: " + ", ".join(f"{k} {v}" for k, v in sc["verdicts"].items())
                     + ("; the verdict FLIPS between seeds" if sc["flips"] else ""))
            for path, r in list(sc["spread"].items())[:12]:
                L.append(f"  - {path}: {r['min']:.4g} … {r['max']:.4g}")
        L.append("")
    L += ["## The C3/C4 tension (SPEC §4)", "",
          "With Weibull strengths an original particle of size d survives its largest octahedral stress Q_i "
          "with probability exp(−(d/d0)³·(Q_i/q0)^m). Were the stress histories the same as in the q0 = 3.0 MPa "
          "group, raising q0 would scale every exponent by k = (3.0/q0)^m, and the crushed fraction F would be "
          "at least k·F_3.0 (SPEC's bound; 1 − e^(−x) is concave) and, sharper, at least 1 − (1 − F_3.0)^k "
          "(y ↦ 1 − (1 − y)^k is convex). A measured fraction below these bounds means crushing changed the "
          "stress histories (cascades, load shed), the only way C3 and C4 can hold together.", ""]
    if report["tension"]:
        L += ["| σ [kPa] | group | F at q0 = 3.0 MPa | k | bound k·F | bound 1−(1−F)^k | measured F | below bound |",
              "|---|---|---|---|---|---|---|---|"]
        for t in report["tension"]:
            L.append(f"| {t['sigma_kPa']:g} | {t['group']} | {t['reference_fraction']:.1%} | {t['k']:.3f} | "
                     f"{t['linear_bound']:.1%} | {t['jensen_bound']:.1%} | {t['measured']:.1%} | "
                     f"{'yes' if t['below_bound'] else 'no'} |")
    else:
        L.append("Not evaluable on this profile: no q0 = 3.0 MPa run with a stronger group at the same stress.")
    return "\n".join(L) + "\n"


def json_safe(x):
    """NaN and inf become null (JSON has neither); containers recursively."""
    if isinstance(x, dict):
        return {k: json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [json_safe(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def _write_atomic(text: str, path: Path) -> None:
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Verdicts on the paper's claims C1–C14.")
    ap.add_argument("--manifest", required=True, type=Path)
    ap.add_argument("--out-dir", required=True, type=Path)
    a = ap.parse_args(argv)
    try:
        manifest = json.loads(a.manifest.read_text(encoding="utf-8"))
        cfg = manifest.get("claims") or load_config()
        if "analysis" not in cfg or "tolerances" not in cfg:
            raise ValueError("the manifest's 'claims' dict lacks 'analysis' or 'tolerances'")
    except (OSError, ValueError) as e:
        print(f"claims: {a.manifest}: {e}", file=sys.stderr)
        return 2
    runs, problems = load_runs(manifest, str(a.manifest))
    report = check(runs, cfg)
    report.update({"profile": manifest.get("profile"), "commit": manifest.get("commit"),
                   "problems": problems, "config": cfg})
    a.out_dir.mkdir(parents=True, exist_ok=True)
    _write_atomic(json.dumps(json_safe(report), indent=1, allow_nan=False, default=str) + "\n", a.out_dir / "claims.json")
    _write_atomic(render_md(report, str(manifest.get("profile")), str(manifest.get("commit"))),
                  a.out_dir / "claims.md")
    for p in problems:
        print(f"claims: warning: {p}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
