#!/usr/bin/python3
"""Inertial-mass scaling of fragments on vs off (docs/spec.md §2.3, "Time step"): the manifest's kind 'scaling' runs
(the "on" run is usually an alias of the main run), τ/σ and crushed originals against
displacement, peak τ/σ and final crushed count with their differences, compared with the
seed-to-seed scatter of the same numbers where the manifest has kind 'seed' runs of the same
group and axial stress. Writes scaling_effect.{png,pdf,caption.md,json}.

Verdict (the effect is "compared with the seed-to-seed scatter", docs/spec.md §2.3): pass when |off − on| is below
the seed range (max − min over the distinct seed runs) for both numbers; not evaluable
without at least two distinct seed runs.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from figures import common, style  # noqa: E402

STEM = "scaling_effect"
OFF_COLOUR = "#1f77b4"
QUANTITIES = (("peak", "peak τ/σ", "{:.3f}"), ("crushed", "crushed originals (final)", "{:.0f}"))


def minmax_band(u_ref: np.ndarray, curves: list[tuple[np.ndarray, np.ndarray]]):
    """(lo, hi) of several (u, y) curves interpolated onto u_ref (NaN outside a curve's range)."""
    ys = np.vstack([np.interp(u_ref, u, y, left=np.nan, right=np.nan) for u, y in curves])
    return np.nanmin(ys, axis=0), np.nanmax(ys, axis=0)


def scaling_on(run: common.Run, manifest: common.Manifest) -> bool:
    """Whether the run had inertial-mass scaling: the manifest's `inertial_mass_scaling`, else
    the result's resolved config, else the name (`_on` / `_off`)."""
    v = run.entry.get("inertial_mass_scaling")
    if v is None:
        v = run.load().crushing.get("inertial_mass_scaling")
    if v is None:
        if run.name.endswith("_off"):
            v = False
        elif run.name.endswith("_on"):
            v = True
        else:
            raise SystemExit(f"{manifest.path}: scaling run {run.name}: on or off is not stated")
    return bool(v)


def numbers(run: common.Run) -> dict:
    """The run's peak and residual τ/σ [-], final crushed originals and crushed fraction [-],
    all from its summary."""
    s = run.summary_data()
    r = common.ratio_numbers(run)
    crushed = s["curves"]["crushed_originals"]
    return {"run": run.name, "seed": run.seed, "peak": r["peak"], "residual": r["residual"],
            "crushed": int(crushed[-1]) if crushed else 0,
            "crushed_fraction": s["crushing"]["crushed_fraction"], "alias_of": run.entry.get("alias_of")}


def seed_samples(manifest: common.Manifest, on: common.Run) -> list[common.Run]:
    """Distinct simulations (one per result file) of the group/stress with scaling on: the kind
    'seed' runs, plus the "on" run when its seed is not among them."""
    seeds = common.select(manifest, kind="seed", group=on.group, sigma=on.sigma_kPa)
    if not seeds:
        return []
    out, paths = [], set()
    for r in seeds + [on]:
        if r.path in paths or (r is on and r.seed in {s.seed for s in out}):
            continue
        paths.add(r.path)
        out.append(r)
    return sorted(out, key=lambda r: (r.seed, r.name))


def compare(on: dict, off: dict, samples: list[dict]) -> dict:
    """Differences off − on against the seed scatter (max − min, and the sample std)."""
    out = {"differences": {q: off[q] - on[q] for q, _, _ in QUANTITIES}, "scatter": {}, "verdicts": {}}
    out["differences"]["residual"] = off["residual"] - on["residual"]
    if len(samples) < 2:
        out["verdict"] = "not evaluable"
        out["reason"] = ("no seed runs of this group and axial stress in the manifest" if not samples else
                         "one distinct seed run: no scatter")
        return out
    for q, _, _ in QUANTITIES:
        v = np.array([s[q] for s in samples], dtype=float)
        rng = float(v.max() - v.min())
        d = abs(out["differences"][q])
        out["scatter"][q] = {"range": rng, "std": float(v.std(ddof=1)), "n": len(v)}
        out["verdicts"][q] = "pass" if d < rng or d == 0 else "fail"
    ok = all(v == "pass" for v in out["verdicts"].values())
    out["verdict"] = "pass" if ok else "fail"
    out["reason"] = "; ".join(
        f"{label}: off − on = {style.num(out['differences'][q], fmt.replace('{:', '{:+'))}, in size "
        f"{'<' if out['verdicts'][q] == 'pass' else '≥'} the seed range {fmt.format(out['scatter'][q]['range'])}"
        for q, label, fmt in QUANTITIES)
    return out


def study(manifest: common.Manifest, runs: list[common.Run]) -> list[dict]:
    out = []
    for g in common.groups(runs):
        for s in common.sigmas([r for r in runs if r.group == g]):
            pair = [r for r in runs if r.group == g and r.sigma_kPa == s]
            on = [r for r in pair if scaling_on(r, manifest)]
            off = [r for r in pair if not scaling_on(r, manifest)]
            if len(on) != 1 or len(off) != 1:
                raise SystemExit(f"{manifest.path}: scaling runs of {g} at {s:g} kPa: need one on and one "
                                 f"off, have {len(on)} on and {len(off)} off")
            samples = seed_samples(manifest, on[0])
            n_on, n_off = numbers(on[0]), numbers(off[0])
            n_seeds = [numbers(r) for r in samples]
            out.append({"group": g, "sigma_kPa": s, "on_run": on[0], "off_run": off[0], "seed_runs": samples,
                        "on": n_on, "off": n_off, "seeds": n_seeds, "comparison": compare(n_on, n_off, n_seeds)})
    return out


def _name(n: dict) -> str:
    return n["run"] + (f" (= {n['alias_of']})" if n.get("alias_of") else "")


def caption_tables(cases: list[dict]) -> str:
    t = ["| group | σn (kPa) | scaling | run | peak τ/σ | residual τ/σ | crushed originals (final) | "
         "crushed fraction |", "|---|---|---|---|---|---|---|---|"]
    for c in cases:
        for key in ("on", "off"):
            n = c[key]
            t.append(f"| {c['group']} | {c['sigma_kPa']:g} | {key} | {_name(n)} | {n['peak']:.3f} | "
                     f"{n['residual']:.3f} | {n['crushed']} | {100 * n['crushed_fraction']:.1f} % |")
        d = c["comparison"]["differences"]
        t.append(f"| {c['group']} | {c['sigma_kPa']:g} | off − on | | {style.num(d['peak'], '{:+.3f}')} | "
                 f"{style.num(d['residual'], '{:+.3f}')} | {style.num(d['crushed'], '{:+.0f}')} | |")
    s = ["| group | σn (kPa) | seed | run | peak τ/σ | crushed originals (final) |", "|---|---|---|---|---|---|"]
    for c in cases:
        for n in c["seeds"]:
            s.append(f"| {c['group']} | {c['sigma_kPa']:g} | {n['seed']} | {_name(n)} | {n['peak']:.3f} | {n['crushed']} |")
        sc = c["comparison"]["scatter"]
        if sc:
            s.append(f"| {c['group']} | {c['sigma_kPa']:g} | range (std) | {sc['peak']['n']} seeds | "
                     f"{sc['peak']['range']:.3f} ({sc['peak']['std']:.3f}) | "
                     f"{sc['crushed']['range']:.0f} ({sc['crushed']['std']:.1f}) |")
    v = ["| group | σn (kPa) | comparison | verdict |", "|---|---|---|---|"]
    for c in cases:
        cm = c["comparison"]
        v.append(f"| {c['group']} | {c['sigma_kPa']:g} | {cm['reason']} | **{cm['verdict']}** |")
    out = "Scaling on and off:\n\n" + "\n".join(t)
    if len(s) > 2:
        out += "\n\nSeed-to-seed scatter (scaling on, distinct simulations):\n\n" + "\n".join(s)
    return out + "\n\nVerdict (the change is less than the run-to-run scatter):\n\n" + "\n".join(v)


def draw(cases: list[dict]):
    import matplotlib.pyplot as plt
    n = len(cases)
    fig, axes = plt.subplots(n, 2, figsize=(7.0, 2.7 * n + 0.5), squeeze=False)
    for i, c in enumerate(cases):
        ax_t, ax_c = axes[i]
        colour = style.group_colour(c["group"])
        where = f"{style.group_label(c['group'])}, {style.sigma_label(c['sigma_kPa'])}"
        on_res, off_res = c["on_run"].load(), c["off_run"].load()
        if len(c["seed_runs"]) >= 2:
            lab = f"shaded: min–max over {len(c['seed_runs'])} seeds (scaling on)"
            for ax, fn in ((ax_t, common.stress_ratio_curve), (ax_c, common.crushed_originals_curve)):
                u_ref = fn(on_res)[0]
                lo, hi = minmax_band(u_ref, [fn(r.load()) for r in c["seed_runs"]])
                ax.fill_between(u_ref, lo, hi, color=colour, alpha=0.18, linewidth=0, label=lab)
        for res, key, col in ((on_res, "on", colour), (off_res, "off", OFF_COLOUR)):
            lab = f"inertial-mass scaling {key}"
            ax_t.plot(*common.stress_ratio_curve(res), color=col, label=lab)
            ax_c.plot(*common.crushed_originals_curve(res), color=col, label=lab)
        cm = c["comparison"]
        d = cm["differences"]
        sc = cm["scatter"]
        scatter = (f"seed range: {sc['peak']['range']:.3f}, {sc['crushed']['range']:.0f}" if sc else "no seed scatter")
        text = (f"off − on: peak {style.num(d['peak'], '{:+.3f}')}, crushed {style.num(d['crushed'], '{:+.0f}')}\n"
                f"{scatter} → {cm['verdict']}")
        ax_t.text(0.97, 0.05, text, transform=ax_t.transAxes,
                  ha="right", va="bottom", fontsize=6.5,
                  bbox=dict(boxstyle="round,pad=0.25", facecolor="white", edgecolor="#bbbbbb", alpha=0.9))
        style.panel_title(ax_t, 2 * i, f"τ/σ, {where}", fontsize=7.5)
        style.panel_title(ax_c, 2 * i + 1, f"originals crushed (off − on: {style.num(d['crushed'], '{:+.0f}')})", fontsize=7.5)
        ax_t.set_ylabel("$\\tau/\\sigma_n$")
        ax_c.set_ylabel("crushed originals")
        for ax in axes[i]:
            ax.set_xlabel("shear displacement (mm)")
            ax.set_xlim(left=0)
            ax.set_ylim(bottom=0)
    fig.tight_layout()
    common.figure_legend(fig, list(axes.ravel()))
    return fig


CAPTION = ("Inertial-mass scaling of fragments (config key crushing.inertial_mass_scaling: fragments keep "
           "their parent's inertial mass, so the originals set the time step; off: physical inertia and a time step "
           "for the smallest fragment, docs/shear.md) on and off, same specimen and shear: stress ratio "
           "τ/σn (τ the horizontal force on the upper half over the nominal area) and originals crushed (series "
           "crush_events[:, 0]) against shear displacement. {band}{peak} Verdict: the switch changes peak τ/σ "
           "and the final crushed count by less than the seed-to-seed range (max − min over the distinct seed "
           "runs of the same group and axial stress). {verdicts} The numbers are also in `{stem}.json`.")


def _case_json(c: dict) -> dict:
    return {k: v for k, v in c.items() if k not in ("on_run", "off_run", "seed_runs")}


def main(argv=None) -> None:
    args = common.parser(__doc__.splitlines()[0]).parse_args(argv)
    m = common.load_manifest(args.manifest)
    runs = common.select(m, kind="scaling")
    args.out_dir.mkdir(parents=True, exist_ok=True)
    head = {"profile": m.profile, "commit": m.commit}
    if not runs:
        common.not_run_figure(args, STEM, "Inertial-mass scaling on vs off",
                              "the manifest has no runs of kind 'scaling'",
                              "Inertial-mass scaling of fragments on vs off: not run in this profile (no runs of "
                              "kind 'scaling' in the manifest; config key `scaling.enabled`).", m)
        common.write_json(args.out_dir, STEM, head | {"status": "not run", "cases": []})
        return
    cases = study(m, runs)
    band = ("Shaded: min–max over the seed runs with scaling on. "
            if any(len(c["seed_runs"]) >= 2 for c in cases) else "The profile has no seed runs to compare with. ")
    verdicts = " ".join(f"{c['group']} at {c['sigma_kPa']:g} kPa: **{c['comparison']['verdict']}** "
                        f"({c['comparison']['reason']})." for c in cases)
    caption = CAPTION.format(band=band, peak=common.peak_note(runs, m), verdicts=verdicts, stem=STEM)
    fig = draw(cases)
    used = [r for c in cases for r in [c["on_run"], c["off_run"], *c["seed_runs"]]]
    common.finish(fig, args, STEM, caption, used, m, caption_tables(cases))
    common.write_json(args.out_dir, STEM, head | {"status": "run", "cases": [_case_json(c) for c in cases]})


if __name__ == "__main__":
    main()
