# Helpers of the rules (no rules here: the linter wants functions and rules apart).
# PLAN (workflow/scripts/runs.py) knows every state, run and manifest entry of the profile.


def config_digest(name):
    """Digest of the engine config of a state or run: a param of prepare/shear, so that a run
    reruns when its config changes (Snakemake's params trigger) and not when its YAML file is
    merely rewritten (the consumers take the file as ancient())."""
    text = json.dumps(PLAN.run_config(name), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def state_of(wildcards):
    """The specimen (state file) a shear run starts from."""
    return PLAN.state_path(PLAN.simulation(wildcards.run)["state"])


def simulation_results():
    return [PLAN.result_path(e["name"]) for e in PLAN.simulations()]


def simulation_summaries():
    return [PLAN.summary_path(e["name"]) for e in PLAN.simulations()]


def vtk_outputs():
    """VTK folders to export: vtk.runs (names) if given, else every run of vtk.kinds."""
    v = config.get("vtk", {})
    if not v.get("enabled", False):
        return []
    sims = PLAN.simulations()
    if v.get("runs"):
        names = {e["name"] for e in sims}
        unknown = [n for n in v["runs"] if n not in names]
        if unknown:
            raise WorkflowError(f"config: vtk.runs: no such run in profile {config['profile']}: {', '.join(unknown)}")
        return [f"{P}/vtk/{n}" for n in v["runs"]]
    kinds = set(v.get("kinds", ["main"]))
    return [f"{P}/vtk/{e['name']}" for e in sims if e["kind"] in kinds]


def figure_outputs(name):
    return [f"{FIG_DIR}/{name}.png", f"{FIG_DIR}/{name}.pdf", f"{FIG_DIR}/{name}.caption.md"]


def figure_extra_inputs(name):
    """Fig. 6 draws the engine's own fragment pattern."""
    return {"fragments": f"{P}/fragments.json"} if name == "fig06_fragments" else {}


def figure_extra_args(wildcards, input):
    return f"--fragments {input.fragments}" if "fragments" in input.keys() else ""


def claims_modules():
    """The claims package and the modules it reads (an edit reruns the claims)."""
    return sorted(glob.glob("analysis/claims/*.py")) + ["analysis/config.py", "analysis/metrics.py"]



def protocol_summaries(wildcards):
    """The summaries of one protocol table (analysis/protocol.py): `ensemble` or a variant."""
    try:
        return PLAN.variant_summaries(wildcards.table)
    except ValueError as e:
        raise WorkflowError(str(e))


def protocol_outputs():
    """Every table of the profile's protocol study, every comparison and series it lists."""
    tables = ["ensemble"] + list(config.get("variants") or {})
    out = [f"{P}/protocol/{t}.{ext}" for t in tables for ext in ("csv", "md")]
    out += [f"{P}/protocol/{t}_curves.csv" for t in tables]
    try:
        stems = PLAN.comparison_stems()
    except ValueError as e:
        raise WorkflowError(str(e))
    out += [f"{P}/protocol/{stem}.{ext}" for stem in stems for ext in ("md", "png")]
    return out + [f"{P}/protocol/series_{name}.png" for name in config.get("series") or {}]


def protocol_series_tables(name):
    """The tables of the profile's series `name` in its order, each `ensemble` or a variant."""
    tables = list((config.get("series") or {}).get(name) or [])
    known = ["ensemble"] + list(config.get("variants") or {})
    if not tables or any(t not in known for t in tables):
        raise WorkflowError(f"series.{name}: {tables!r} must list tables of this profile ({', '.join(known)})")
    return tables


def protocol_series_labels(name):
    """The legend labels of a series, shell-quoted: a mapping gives them, a list uses the names."""
    series = config["series"][name]
    return " ".join(shlex.quote(str(series[t]) if isinstance(series, dict) else t)
                    for t in protocol_series_tables(name))


def study_table_file(other, table, suffix):
    """A study's finished table file (TABLE + suffix: ".csv", "_curves.csv"):
    results/OTHER/protocol/ when this machine ran that study, else the copy committed in
    docs/protocol/OTHER/."""
    own = os.path.join(os.path.dirname(P), f"{other}/protocol/{table}{suffix}")
    committed = f"docs/protocol/{other}/{table}{suffix}"
    if os.path.exists(own) or not os.path.exists(committed):
        return own
    return committed


def protocol_study_file(suffix):
    """Another study's table file for the rules that compare with it (study_table_file)."""
    return lambda wildcards: study_table_file(wildcards.other, wildcards.a, suffix)


def protocol_trend_spec(name):
    """The profile's trend `name` as protocol_trend.py's spec: each point's table is this
    profile's (TABLE: its result here) or a finished table of a study (PROFILE/TABLE, this
    profile's too: study_table_file)."""
    t = (config.get("trends") or {}).get(name)
    if t is None:
        raise WorkflowError(f"trends.{name}: no such trend in profile {config['profile']}")
    known = ["ensemble"] + list(config.get("variants") or {})
    lines = []
    for label, pts in t["lines"].items():
        points = []
        for table, x in pts.items():
            if "/" in table:
                other, a = table.split("/", 1)
                file = study_table_file(other, a, ".csv")
            elif table in known:
                file = f"{P}/protocol/{table}.csv"
            else:
                raise WorkflowError(f"trends.{name}.lines.{label}: {table!r} is neither a table of this "
                                    f"profile ({', '.join(known)}) nor PROFILE/TABLE")
            points.append({"table": table, "x": x, "file": file})
        lines.append({"label": str(label), "points": points})
    return {"x_label": t["x_label"], "log_x": bool(t.get("log_x", False)), "measures": t["measures"],
            "lines": lines}


def protocol_trend_files(name):
    return sorted({p["file"] for line in protocol_trend_spec(name)["lines"] for p in line["points"]})


def protocol_trend_outputs():
    """The profile's trends (target `trends`): figure and table of each."""
    return [f"{P}/protocol/trend_{name}.{ext}" for name in config.get("trends") or {} for ext in ("png", "md")]
