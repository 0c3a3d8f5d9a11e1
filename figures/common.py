"""What every figure script shares: the CLI, the manifest, run selection, captions, panels.

CLI (docs/pipeline.md): `figures/figNN_<subject>.py --manifest MANIFEST.json --out-dir DIR`
writes DIR/figNN_<subject>.png, .pdf and .caption.md. Results are read only through
analysis.reader.load_result.
"""
from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from analysis import metrics  # noqa: E402
from analysis.reader import ShearResult, load_result  # noqa: E402
from figures import style  # noqa: E402

KINDS = ("main", "ensemble", "validation", "rate", "seed", "scaling")  # docs/pipeline.md, Manifest
QUASI_STATIC_I = 1e-3  # SPEC §2.4: the default shear velocity keeps I <= 1e-3
PAPER_VELOCITY_MM_S = 0.02  # the paper's laboratory loading rate


# ---------------------------------------------------------------- CLI and manifest
def parser(description: str) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=description)
    p.add_argument("--manifest", required=True, type=Path, help="results/<profile>/manifest.json")
    p.add_argument("--out-dir", required=True, type=Path, help="directory for the PNG, PDF and caption")
    return p


@dataclass
class Run:
    name: str
    kind: str
    group: str
    q0_MPa: float | None
    sigma_kPa: float
    seed: int
    shear_velocity_mm_s: float | None
    result: str          # as written in the manifest (relative to the repository root)
    path: Path           # resolved
    summary: str | None = None
    _loaded: ShearResult | None = field(default=None, repr=False)

    def load(self) -> ShearResult:
        if self._loaded is None:
            self._loaded = load_result(self.path)
        return self._loaded


@dataclass
class Manifest:
    path: Path
    profile: str
    commit: str
    description: str
    runs: list[Run]
    raw: dict


def resolve(path_text: str) -> Path:
    """Manifest paths are relative to the repository root (absolute ones are kept)."""
    p = Path(path_text)
    return p if p.is_absolute() else REPO / p


def load_manifest(path: Path) -> Manifest:
    raw = json.loads(Path(path).read_text(encoding="utf-8"))
    runs = []
    for i, r in enumerate(raw.get("runs", [])):
        missing = [k for k in ("name", "kind", "group", "sigma_kPa", "result") if k not in r]
        if missing:
            raise SystemExit(f"{path}: runs[{i}] lacks {', '.join(missing)}")
        if r["kind"] not in KINDS:
            raise SystemExit(f"{path}: runs[{i}] ({r['name']}): kind {r['kind']!r} is not one of {KINDS}")
        runs.append(Run(name=r["name"], kind=r["kind"], group=r["group"], q0_MPa=r.get("q0_MPa"),
                        sigma_kPa=float(r["sigma_kPa"]), seed=int(r.get("seed", 0)),
                        shear_velocity_mm_s=r.get("shear_velocity_mm_s"), result=r["result"],
                        path=resolve(r["result"]), summary=r.get("summary")))
    return Manifest(path=Path(path), profile=str(raw.get("profile", "?")), commit=str(raw.get("commit", "?")),
                    description=str(raw.get("description", "")), runs=runs, raw=raw)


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


def inertial_number(res: ShearResult) -> tuple[float, float]:
    """(mean, max) inertial number over the shear stage (nan if the series lacks it)."""
    if "inertial_number" not in res.series:
        return float("nan"), float("nan")
    i = res.series["inertial_number"][shear_rows(res)]
    i = i[np.isfinite(i)]
    return (float(i.mean()), float(i.max())) if i.size else (float("nan"), float("nan"))


def analysis_params(manifest: Manifest) -> dict:
    """The metric parameters (smoothing window, ...) the summaries and claims use: the
    manifest's copy of config/claims.yaml, else that file through analysis.config."""
    params = (manifest.raw.get("claims") or {}).get("analysis")
    if params:
        return dict(params)
    try:
        from analysis.config import load_config
        return dict(load_config(None)["analysis"])
    except (ImportError, OSError, KeyError, ValueError):
        return {}


def peak(res: ShearResult, manifest: Manifest, column: str = "shear_stress_nominal") -> tuple[float, float]:
    """(displacement [m], peak shear stress [Pa]) over the shear stage, as analysis.metrics
    defines it (on the curve smoothed over the claims' `smooth_mm` window)."""
    m = shear_rows(res)
    window = float(analysis_params(manifest).get("smooth_mm", 0.0)) * 1e-3
    tau_p, u_p = metrics.peak(res.series["shear_displacement"][m], res.series[column][m], window)
    return u_p, tau_p


def residual(res: ShearResult, manifest: Manifest, column: str = "shear_stress_nominal") -> float:
    """Residual shear stress [Pa] over the shear stage, as analysis.metrics.residual defines it
    (mean over the claims' `residual_fraction` of the displacement, the summaries' value)."""
    m = shear_rows(res)
    fraction = float(analysis_params(manifest).get("residual_fraction", 0.1))
    return metrics.residual(res.series["shear_displacement"][m], res.series[column][m], fraction)


def peak_note(manifest: Manifest) -> str:
    w = analysis_params(manifest).get("smooth_mm", 0.0)
    return (f"Peak shear stress as analysis.metrics.peak defines it: the maximum of the curve smoothed "
            f"by a running mean over {w:g} mm of displacement (config/claims.yaml `analysis.smooth_mm`).")


def envelope(sigma_pa, tau_pa) -> dict | None:
    """analysis.metrics.envelope_fit (τ = c + σ·tan φ), None with fewer than two axial stresses."""
    if len(np.unique(np.asarray(sigma_pa, float))) < 2:
        return None
    return metrics.envelope_fit(sigma_pa, tau_pa)


def seed_band(manifest: Manifest, run: Run, column: str, scale: float):
    """(u [mm], lo, hi) across the main run and the manifest's kind 'seed' runs of its group
    and axial stress, on the main run's displacement grid; None when there are no seed runs."""
    extra = select(manifest, kind="seed", group=run.group, sigma=run.sigma_kPa)
    if not extra:
        return None
    u, y = curve(run.load(), column, scale)
    ys = [y]
    for r in extra:
        ue, ye = curve(r.load(), column, scale)
        ys.append(np.interp(u, ue, ye, left=np.nan, right=np.nan))
    ys = np.vstack(ys)
    return u, np.nanmin(ys, axis=0), np.nanmax(ys, axis=0), [run] + extra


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


def curves_per_sigma(manifest: Manifest, runs: list[Run], column: str, scale: float, ylabel: str,
                     used: list[Run], zero_line: bool = False, sharey: bool = False):
    """Figs. 10 and 12: one panel per axial stress, one curve per group (group colours),
    min-max band over the kind 'seed' runs where the manifest has them."""
    ss = sigmas(runs)
    fig, axes = panel_grid(len(ss), sharex=True, sharey=sharey)
    for k, (ax, s) in enumerate(zip(axes, ss)):
        for run in [r for r in runs if r.sigma_kPa == s]:
            c = style.group_colour(run.group)
            u, y = curve(run.load(), column, scale)
            ax.plot(u, y, color=c, label=style.group_label(run.group))
            used.append(run)
            band = seed_band(manifest, run, column, scale)
            if band is not None:
                ub, lo, hi, band_runs = band
                ax.fill_between(ub, lo, hi, color=c, alpha=0.18, linewidth=0,
                                label="shaded: min–max over repeat seeds")
                used.extend(band_runs[1:])
        if zero_line:
            ax.axhline(0.0, color="#888888", linewidth=0.6, zorder=0)
        ax.set_xlabel("shear displacement (mm)")
        ax.set_ylabel(ylabel)
        ax.set_xlim(left=0)
        ax.tick_params(labelbottom=True, labelleft=True)
        style.panel_title(ax, k, style.sigma_label(s))
    fig.tight_layout()
    figure_legend(fig, axes)
    return fig, axes


def curve_figure(stem: str, column: str, scale: float, ylabel: str, caption: str, argv=None, **kw) -> None:
    """The whole of Figs. 10 and 12: a series column against displacement for the main runs."""
    args, m, runs = setup(f"{stem}: {ylabel} against shear displacement", "main", argv)
    used: list[Run] = []
    fig, _ = curves_per_sigma(m, runs, column, scale, ylabel, used, **kw)
    finish(fig, args, stem, caption.format(width_mm=runs[0].load().box_width * 1e3), used, m)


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
        i_mean, i_max = inertial_number(r.load())
        rows.append(f"| {r.name} | {r.kind} | {r.group} | {r.sigma_kPa:g} | {r.seed} | "
                    f"{_fmt(r.shear_velocity_mm_s, '{:g}')} | {_fmt(i_mean)} | {_fmt(i_max)} | `{r.result}` |")
    if not rows:
        return ["No engine runs: see the caption for the input."]
    return ["| run | kind | group | σn (kPa) | seed | shear velocity (mm/s) | I mean | I max | result |",
            "|---|---|---|---|---|---|---|---|---|"] + rows


def rate_note(runs: list[Run]) -> str:
    """The loading-rate sentence: the paper's 0.02 mm/s cannot be simulated; say what was used."""
    vs = sorted({r.shear_velocity_mm_s for r in runs if r.shear_velocity_mm_s is not None})
    imax = [inertial_number(r.load())[1] for r in runs]
    imax = [i for i in imax if np.isfinite(i)]
    if not vs and not imax:
        return ""
    text = (f"Loading rate: the paper sheared at {PAPER_VELOCITY_MM_S} mm/s; these runs at "
            f"{', '.join(f'{v:g}' for v in vs) or '?'} mm/s")
    if imax:
        top = max(imax)
        verdict = "quasi-static" if top <= QUASI_STATIC_I else "ABOVE the quasi-static limit"
        text += (f", inertial number I ≤ {top:.2g} over the shear stage ({verdict}: "
                 f"SPEC §2.4 asks I ≤ {QUASI_STATIC_I:g})")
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
    style.write_text_atomic(path, "\n".join(lines) + "\n")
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


# ---------------------------------------------------------------- Figs. 13-14: contact force roses
ROSE_GROUPS = ("unbreakable", "q3.00", "q5.50")  # strongest contrast: no crushing, weakest, strongest
PLANE_AXES = {"xz": ("x", "z"), "xy": ("x", "y")}


def rose_parser(description: str) -> argparse.ArgumentParser:
    p = parser(description)
    p.add_argument("--sigma", type=float, default=None,
                   help="axial stress [kPa] to draw (default: the largest of the profile's main runs)")
    p.add_argument("--groups", default=",".join(ROSE_GROUPS),
                   help="comma-separated groups to overlay (those absent are skipped; none present: all)")
    return p


def _step_outline(centres: np.ndarray, values: np.ndarray, sector: float):
    """The rose as a closed stepped outline: each sector an arc at its value (NaN as 0)."""
    v = np.nan_to_num(values, nan=0.0)
    th, r = [], []
    for c, val in zip(centres, v):
        arc = np.linspace(c - sector / 2, c + sector / 2, 6)
        th.extend(arc)
        r.extend([val] * len(arc))
    return np.array(th + th[:1]), np.array(r + r[:1])


def rose_figure(plane: str, stem: str, what: str, argv=None) -> None:
    """Figs. 13 (plane 'xz') and 14 ('xy'): normal and tangential contact force roses at the
    snapshots (0/10/20 % of the box width), the selected groups overlaid, one axial stress."""
    from analysis import fabric
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator
    args = rose_parser(f"{stem}: contact force roses, {what} projection").parse_args(argv)
    m = load_manifest(args.manifest)
    main_runs = require(select(m, kind="main"), "main", m)
    sigma = args.sigma if args.sigma is not None else max(sigmas(main_runs))
    at_sigma = require(select(m, kind="main", sigma=sigma), f"main σn = {sigma:g} kPa", m)
    wanted = [g.strip() for g in args.groups.split(",") if g.strip()]
    runs = [r for r in at_sigma if r.group in wanted] or at_sigma
    n_snap = max(len(r.load().snapshots) for r in runs)
    sector = np.radians(10.0)
    h_name, v_name = PLANE_AXES[plane]
    forces = (("fn", "normal", "mean normal force $|f_n|$ (N)"),
              ("ft", "tangential", "mean tangential force $|f_t|$ (N)"))
    fig, axes = plt.subplots(2, n_snap, figsize=(2.45 * n_snap, 6.0), subplot_kw={"projection": "polar"},
                             squeeze=False)
    table = ["| run | snapshot | u (mm) | force | contacts | f0 (N) | a | θa (°) |", "|---|---|---|---|---|---|---|---|"]
    roses = {}
    for run in runs:
        res = run.load()
        for j, snap in enumerate(res.snapshots):
            c = fabric.contact_forces(snap)
            for key, name, _ in forces:
                if len(c[key]) < 3:
                    continue
                cen, val = fabric.rose(c["normal"], c[key], plane, sector_deg=10.0)
                f0, a, th = fabric.fourier_anisotropy(cen, val)
                roses[(run.name, j, key)] = (cen, val, a, th)
                table.append(f"| {run.name} | {j} | {snap.shear_displacement * 1e3:.1f} | {name} | {len(c[key])} | "
                             f"{f0:.3g} | {a:.3f} | {np.degrees(th):.1f} |")
    for i, (key, name, rlabel) in enumerate(forces):
        rmax = max([np.nanmax(v[1]) for k, v in roses.items() if k[2] == key] + [1e-12]) * 1.08
        for j in range(n_snap):
            ax = axes[i, j]
            notes = []
            u_mm = None
            for run in runs:
                if (run.name, j, key) not in roses:
                    continue
                cen, val, a, th = roses[(run.name, j, key)]
                snap = run.load().snapshots[j]
                u_mm, frac = snap.shear_displacement * 1e3, 100 * snap.shear_displacement / run.load().box_width
                t, r = _step_outline(cen, val, sector)
                colour = style.group_colour(run.group)
                ax.plot(t, r, color=colour, linewidth=1.0, label=style.group_label(run.group))
                notes.append((colour, f"a = {a:.2f}, θa = {int(round(np.degrees(th))) % 180}°"))
            ax.set_ylim(0, rmax)
            ax.set_thetagrids(np.arange(0, 360, 45),
                              [f"0° (+{h_name})", "45°", f"90° (+{v_name})", "135°", "180°", "225°", "270°", "315°"],
                              fontsize=6)
            ax.tick_params(axis="y", labelsize=5.5)
            ax.yaxis.set_major_locator(MaxNLocator(3))
            ax.set_rlabel_position(67.5)
            if u_mm is not None:
                style.panel_title(ax, i * n_snap + j, f"{name}, u = {u_mm:.1f} mm ({frac:.0f} %)", pad=12)
            for n, (colour, text) in enumerate(notes):
                ax.text(0.5, -0.17 - 0.075 * n, text, transform=ax.transAxes, ha="center", va="top",
                        color=colour, fontsize=6)
        axes[i, 0].text(-0.32, 0.5, rlabel, transform=axes[i, 0].transAxes, rotation=90, ha="center",
                        va="center")
    figure_legend(fig, list(axes.ravel()), title=style.sigma_label(sigma))
    fig.tight_layout(h_pad=3.0 + 0.6 * len(runs))
    ref = max(runs, key=lambda r: len(r.load().snapshots)).load()
    snap_text = (", ".join(f"{sn.shear_displacement * 1e3:.1f}" for sn in ref.snapshots) + " mm, i.e. "
                 + ", ".join(f"{100 * sn.shear_displacement / ref.box_width:.0f}" for sn in ref.snapshots)
                 + " % of the box width")
    caption = (f"Contact force roses in the {what} ({h_name}–{v_name}) projection, {style.sigma_label(sigma)}"
               f"".replace("$\\sigma_n$", "σn") +
               f": mean contact force per 10° sector of the contact-normal direction projected on the "
               f"{h_name}–{v_name} plane (centrosymmetric: each contact counts at θ and θ + 180°), normal "
               f"force (top) and tangential force (bottom), at the snapshots u = {snap_text} (the paper's: 0, 10 "
               f"and 20 %); groups overlaid in their colours (particle–particle contacts only; analysis.fabric). "
               f"θ is measured from +{h_name} towards +{v_name}. Under each rose: the second-order Fourier "
               f"anisotropy f(θ) = f0·[1 + a·cos 2(θ − θa)] of each group.")
    finish(fig, args, stem, caption, runs, m, "Fourier fits:\n\n" + "\n".join(table))


# ---------------------------------------------------------------- issue 6: rate and scaling studies
def entry(manifest: Manifest, run: Run) -> dict:
    """The manifest's own entry of a run (velocity_factor, inertial_mass_scaling, alias_of, ...)."""
    for r in manifest.raw.get("runs", []):
        if r.get("name") == run.name:
            return r
    return {}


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


def ratio_numbers(run: Run, manifest: Manifest, column: str = "shear_stress_nominal") -> dict | None:
    """Peak and residual τ/σ of a run (peak, residual as the summaries define them), None if
    the result has no such column (e.g. shear_stress_lower_box in older files)."""
    res = run.load()
    if column not in res.series:
        return None
    sigma = res.axial_stress
    u_p, tau_p = peak(res, manifest, column)
    return {"peak": float(metrics.stress_ratio(tau_p, sigma)), "peak_displacement_mm": u_p * 1e3,
            "residual": float(metrics.stress_ratio(residual(res, manifest, column), sigma))}


def rel_change(value: float | None, ref: float | None) -> float | None:
    """(value − ref) / |ref|, None when either is missing or ref is 0."""
    if value is None or ref is None or not np.isfinite(value) or not np.isfinite(ref) or ref == 0:
        return None
    return float((value - ref) / abs(ref))


def minmax_band(u_ref: np.ndarray, curves: list[tuple[np.ndarray, np.ndarray]]):
    """(lo, hi) of several (u, y) curves interpolated onto u_ref (NaN outside a curve's range)."""
    ys = np.vstack([np.interp(u_ref, u, y, left=np.nan, right=np.nan) for u, y in curves])
    return np.nanmin(ys, axis=0), np.nanmax(ys, axis=0)


def pct(v: float | None, f: str = "{:+.2f} %") -> str:
    """A relative change as a signed percentage with a true minus ('–' when missing)."""
    return "–" if v is None else style.num(100.0 * v, f)


def write_json(out_dir: Path, stem: str, data: dict) -> Path:
    """DIR/STEM.json (sorted keys, fixed indent: byte-stable), atomically."""
    path = Path(out_dir) / f"{stem}.json"
    style.write_text_atomic(path, json.dumps(data, indent=1, sort_keys=True, allow_nan=False) + "\n")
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
