"""What every figure script shares: the CLI, run selection, captions, panels and plotting helpers.

CLI (docs/pipeline.md): `figures/figNN_<subject>.py --manifest MANIFEST.json --out-dir DIR`
writes DIR/figNN_<subject>.png, .pdf and .caption.md. The manifest is read by
analysis.manifest, curves and particles through analysis.reader; the numbers a figure
reports (peak, residual, inertial number, crushed fraction) are the per-run summaries'
(analysis.summarise, defined in analysis.metrics), never recomputed here. A figure's own
body lives in its script (figures/figNN_<subject>.py).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from analysis import metrics  # noqa: E402
from analysis.atomic import write_text_atomic  # noqa: E402
from analysis.manifest import Manifest, Run, load_manifest  # noqa: E402,F401  (figure scripts use these)
from analysis.reader import ShearResult  # noqa: E402
from figures import style  # noqa: E402

QUASI_STATIC_I = 1e-3  # docs/spec.md §2.4: the default shear velocity keeps I <= 1e-3
PAPER_VELOCITY_MM_S = 0.02  # the paper's laboratory loading rate


# ---------------------------------------------------------------- CLI and manifest
def parser(description: str) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=description)
    p.add_argument("--manifest", required=True, type=Path, help="results/<profile>/manifest.json")
    p.add_argument("--out-dir", required=True, type=Path, help="directory for the PNG, PDF and caption")
    return p


def group_rank(group: str) -> int:
    return style.GROUPS.index(group) if group in style.GROUPS else len(style.GROUPS)


def select(manifest: Manifest, kind: str | None = None, group: str | None = None,
           sigma: float | None = None) -> list[Run]:
    """Runs matching kind/group/sigma, ordered by group (style.GROUPS), axial stress, seed, name."""
    out = [r for r in manifest.runs
           if (kind is None or r.kind == kind) and (group is None or r.group == group)
           and (sigma is None or abs(r.sigma_kPa - sigma) < 1e-9)]
    return sorted(out, key=lambda r: (group_rank(r.group), r.group, r.sigma_kPa, r.seed, r.name))


def require(runs: list[Run], what: str, manifest: Manifest) -> list[Run]:
    if not runs:
        raise SystemExit(f"{manifest.path}: no {what} runs in profile {manifest.profile!r}; nothing to draw")
    return runs


def setup(description: str, kind: str, argv=None, arg_parser: argparse.ArgumentParser | None = None):
    """Parses the CLI, loads the manifest and selects its runs of `kind` (at least one):
    returns (args, manifest, runs)."""
    args = (arg_parser or parser(description)).parse_args(argv)
    m = load_manifest(args.manifest)
    return args, m, require(select(m, kind=kind), kind, m)


def sigmas(runs: list[Run]) -> list[float]:
    return sorted({r.sigma_kPa for r in runs})


def groups(runs: list[Run]) -> list[str]:
    return sorted({r.group for r in runs}, key=lambda g: (group_rank(g), g))


# ---------------------------------------------------------------- series helpers
def shear_rows(res: ShearResult) -> np.ndarray:
    """Boolean mask of the shear-stage rows of the series (stage 3 shear, 4 done)."""
    st = res.series.get("stage")
    if st is None:
        return np.ones(len(res.series["shear_displacement"]), bool)
    m = st >= 3
    return m if m.any() else np.ones(len(st), bool)


def curve(res: ShearResult, column: str, scale: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """(shear displacement [mm], column * scale) over the shear stage."""
    m = shear_rows(res)
    return res.series["shear_displacement"][m] * 1e3, res.series[column][m] * scale


def inertial_number(run: Run) -> tuple[float, float]:
    """(mean, max) inertial number [-] over the shear stage, the summary's (nan without one)."""
    i = run.summary_data().get("inertial_number") or {}
    return tuple(float("nan") if i.get(k) is None else float(i[k]) for k in ("mean", "max"))


def _stress_record(run: Run, lower_box: bool) -> dict | None:
    s = run.summary_data()
    return s.get("lower_box") if lower_box else {"peak": s["peak"], "residual": s["residual"]}


def peak(run: Run, lower_box: bool = False) -> tuple[float, float]:
    """(displacement [m], peak shear stress [Pa]) as the summary gives them (analysis.metrics
    peak: the maximum of the curve smoothed over `smooth_mm`); lower_box: the stress carried
    into the fixed lower half (nan where the result has no such column)."""
    rec = _stress_record(run, lower_box)
    if rec is None:
        return float("nan"), float("nan")
    return rec["peak"]["displacement_m"], rec["peak"]["tau_Pa"]


def analysis_params(runs: list[Run], manifest: Manifest) -> dict:
    """The metric parameters (smoothing window, residual fraction, ...) the summaries of
    `runs` were computed with; the manifest's copy of config/claims.yaml when there are no runs."""
    for r in runs:
        params = r.summary_data().get("params")
        if params:
            return dict(params)
    return dict((manifest.raw.get("claims") or {}).get("analysis") or {})


def peak_note(runs: list[Run], manifest: Manifest) -> str:
    w = analysis_params(runs, manifest).get("smooth_mm", 0.0)
    return (f"Peak shear stress as analysis.metrics.peak defines it (the per-run summaries' value): the "
            f"maximum of the curve smoothed by a running mean over {w:g} mm of displacement "
            f"(config/claims.yaml `analysis.smooth_mm`).")


def envelope(sigma_pa, tau_pa) -> dict | None:
    """analysis.metrics.envelope_fit (τ = c + σ·tan φ), None with fewer than two axial stresses."""
    if len(np.unique(np.asarray(sigma_pa, float))) < 2:
        return None
    return metrics.envelope_fit(sigma_pa, tau_pa)


def panel_grid(n: int, width: float = 7.0, height_per_row: float = 2.6, **kw):
    """A 1x1, 1x2, 1x3 or 2x2 grid of panels; returns (fig, flat list of n axes)."""
    import matplotlib.pyplot as plt
    ncols = n if n <= 3 else 2
    nrows = int(np.ceil(n / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(width, height_per_row * nrows + 0.4),
                             squeeze=False, **kw)
    axes = list(axes.ravel())
    for ax in axes[n:]:
        ax.set_visible(False)
    return fig, axes[:n]


def figure_legend(fig, axes, ncol: int | None = None, title: str | None = None) -> None:
    """One legend for the whole figure, above the panels, without repeated entries."""
    handles, labels = {}, []
    for ax in axes:
        for h, l in zip(*ax.get_legend_handles_labels()):
            if l not in handles:
                handles[l] = h
                labels.append(l)
    ncol = ncol or (len(labels) if len(labels) <= 4 else (len(labels) + 1) // 2)
    fig.legend([handles[l] for l in labels], labels, loc="lower center", ncol=max(1, ncol),
               bbox_to_anchor=(0.5, 1.0), borderaxespad=0.2, title=title)


# ---------------------------------------------------------------- captions and output
def _fmt(v, f="{:.3g}") -> str:
    return "–" if v is None or (isinstance(v, float) and not np.isfinite(v)) else f.format(v)


def runs_table(runs: list[Run]) -> list[str]:
    seen, rows = set(), []
    for r in runs:
        if r.name in seen:
            continue
        seen.add(r.name)
        i_mean, i_max = inertial_number(r)
        rows.append(f"| {r.name} | {r.kind} | {r.group} | {r.sigma_kPa:g} | {r.seed} | "
                    f"{_fmt(r.shear_velocity_mm_s, '{:g}')} | {_fmt(i_mean)} | {_fmt(i_max)} | `{r.result}` |")
    if not rows:
        return ["No engine runs: see the caption for the input."]
    return ["| run | kind | group | σn (kPa) | seed | shear velocity (mm/s) | I mean | I max | result |",
            "|---|---|---|---|---|---|---|---|---|"] + rows


def rate_note(runs: list[Run]) -> str:
    """The loading-rate sentence: the paper's 0.02 mm/s cannot be simulated; say what was used."""
    vs = sorted({r.shear_velocity_mm_s for r in runs if r.shear_velocity_mm_s is not None})
    imax = [inertial_number(r)[1] for r in runs]
    imax = [i for i in imax if np.isfinite(i)]
    if not vs and not imax:
        return ""
    text = (f"Loading rate: the paper sheared at {PAPER_VELOCITY_MM_S} mm/s; these runs at "
            f"{', '.join(f'{v:g}' for v in vs) or '?'} mm/s")
    if imax:
        top = max(imax)
        verdict = "quasi-static" if top <= QUASI_STATIC_I else "ABOVE the quasi-static limit"
        text += (f", inertial number I ≤ {top:.2g} over the shear stage ({verdict}: "
                 f"docs/spec.md §2.4 asks I ≤ {QUASI_STATIC_I:g})")
    return text + "."


def write_caption(out_dir: Path, stem: str, caption: str, runs: list[Run], manifest: Manifest,
                  extra: str = "") -> Path:
    lines = [f"# {stem}", "", caption.strip(), ""]
    if extra.strip():
        lines += [extra.strip(), ""]
    rn = rate_note(runs)
    if rn:
        lines += [rn, ""]
    lines += [f"Profile: `{manifest.profile}`, commit `{manifest.commit}`.", "", "Runs:", ""]
    lines += runs_table(runs)
    path = Path(out_dir) / f"{stem}.caption.md"
    write_text_atomic(path, "\n".join(lines) + "\n")
    return path


def finish(fig, args, stem: str, caption: str, runs: list[Run], manifest: Manifest, extra: str = "") -> None:
    """Saves the figure (PNG + PDF) and its caption, all atomically."""
    args.out_dir.mkdir(parents=True, exist_ok=True)
    style.save_figure(fig, args.out_dir, stem)
    write_caption(args.out_dir, stem, caption, runs, manifest, extra)


# ---------------------------------------------------------------- Figs. 7-8: crushed particles
CRUSHED_GROUP = "q5.50"  # the paper shows its group six, q0 = 5.5 MPa


def crushed_runs(manifest: Manifest, group: str = CRUSHED_GROUP) -> list[Run]:
    return require(select(manifest, kind="main", group=group), f"main {group}", manifest)


def generation_class(particles: dict) -> np.ndarray:
    """0 intact, 1 crushed once (generation 1), 2 crushed twice or more (generation >= 2)."""
    return np.minimum(particles["generation"].astype(int), 2)


def crushed_title(run: Run) -> str:
    """'σn = 150 kPa: 3.1 % of the originals crushed' from the final state."""
    res = run.load()
    n0 = res.original_count
    intact = int(np.count_nonzero(res.final.particles["generation"] == 0))
    frac = 100.0 * (n0 - intact) / n0 if n0 else float("nan")
    return f"{style.sigma_label(run.sigma_kPa)}: {frac:.1f} % of the {n0:,} originals crushed"


def generation_handles(counts: dict[int, int] | None = None):
    from matplotlib.lines import Line2D
    hs = []
    for g in (0, 1, 2):
        lab = style.GENERATION_LABELS[g]
        hs.append(Line2D([], [], marker="o", linestyle="none", markersize=6, markerfacecolor=style.generation_colour(g),
                         markeredgecolor="#444444", markeredgewidth=0.4, label=lab))
    return hs


def box_outline(res: ShearResult) -> tuple[float, float, float, float]:
    """(width, split height, final height, final shear displacement) [mm]: lower box
    [-W/2, W/2] x [0, H/2], upper box shifted by the displacement, up to the platen."""
    w = res.box_width * 1e3
    h_final = float(res.series["height"][-1]) * 1e3 if "height" in res.series else res.box_height * 1e3
    return w, res.box_height * 1e3 / 2, h_final, res.final.shear_displacement * 1e3


# ---------------------------------------------------------------- rate and scaling studies
def stress_ratio_curve(res: ShearResult, column: str = "shear_stress_nominal") -> tuple[np.ndarray, np.ndarray]:
    """(shear displacement [mm], column / target axial stress) over the shear stage."""
    u, tau = curve(res, column)
    return u, metrics.stress_ratio(tau, res.axial_stress)


def crushed_originals_curve(res: ShearResult) -> tuple[np.ndarray, np.ndarray]:
    """(shear displacement [mm], originals crushed so far): series column crush_events[:, 0]
    (events whose parent is of generation 0); zeros for results without the column."""
    m = shear_rows(res)
    u = res.series["shear_displacement"][m] * 1e3
    ev = res.series.get("crush_events")
    if ev is None:
        return u, np.zeros(len(u), dtype=np.int64)
    return u, np.asarray(ev, dtype=np.int64).reshape(len(res.series["shear_displacement"]), -1)[m, 0]


def ratio_numbers(run: Run, lower_box: bool = False) -> dict | None:
    """Peak and residual τ/σ [-] of a run and the peak's displacement [mm], from its summary;
    lower_box: of the stress carried into the fixed lower half (None where the result has
    no such column)."""
    rec = _stress_record(run, lower_box)
    if rec is None:
        return None
    u = rec["peak"]["displacement_m"]
    return {"peak": rec["peak"]["ratio"], "peak_displacement_mm": None if u is None else u * 1e3,
            "residual": rec["residual"]["ratio"]}


def write_json(out_dir: Path, stem: str, data: dict) -> Path:
    """DIR/STEM.json (sorted keys, fixed indent: byte-stable), atomically."""
    path = Path(out_dir) / f"{stem}.json"
    write_text_atomic(path, json.dumps(data, indent=1, sort_keys=True, allow_nan=False) + "\n")
    return path


def not_run_figure(args, stem: str, title: str, reason: str, caption: str, manifest: Manifest) -> None:
    """The figure of a study the profile does not run: one panel that says so, and its caption."""
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.0, 2.0))
    ax.set_axis_off()
    ax.text(0.5, 0.62, title, ha="center", va="center", fontsize=11, weight="bold", transform=ax.transAxes)
    ax.text(0.5, 0.32, f"not run in profile '{manifest.profile}': {reason}", ha="center", va="center",
            fontsize=8, color="#555555", wrap=True, transform=ax.transAxes)
    finish(fig, args, stem, caption, [], manifest)
