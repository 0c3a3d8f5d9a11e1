"""Sensitivity alternatives of a profile (docs/sensitivity.md): each one undoes one of the
profile's declared departures from the paper (config/departures.yaml), or takes the other
reading of the paper, on the cells that the claims it touches read; the claims are then
judged again on a manifest with its runs in place of the profile's for those cells.

An alternative is one file config/profiles/sensitivity/NAME.yaml (NAME: a lowercase
identifier, also its results folder results/<profile>/sensitivity/NAME/ and its committed
folder data/reference/NAME/):

    profile:     the profile whose departure it undoes (its runs elsewhere stand)
    departure:   the id of that departure in config/departures.yaml (the claims it touches
                 come from there), or, for another reading of the paper that is no departure,
    reading:     its name, with
    claims:      the claims it touches
    label:       a short column title
    description: what it changes and why
    cells:       [{groups: [...], axial_stresses_kPa: [...]}, ...]: the (group, stress) cells
                 it shears, each on the profile's seeds for that group (main.seeds,
                 main.seeds_by_group); a block without groups or stresses takes all of them
    overlay:     engine keys over the profile's: main.run, main.shear_by_group, crushing

Plain functions of the (validated, merged) Snakemake config and of the profile's run plan
(workflow/scripts/runs.py), imported by workflow/rules/sensitivity.smk, by
sensitivity_table.py and by tests/workflow/test_sensitivity.py.
"""
from __future__ import annotations

import copy
import os
import re

import yaml

from runs import Plan, deep_merge, unknown_keys

NAME_RE = re.compile(r"^[a-z][a-z0-9_]*$")
IDS = [f"C{i}" for i in range(1, 15)]
TOP_KEYS = {"profile", "departure", "reading", "claims", "label", "description", "cells", "overlay"}
CELL_KEYS = {"groups", "axial_stresses_kPa"}
# Only what leaves the matrix the profile's: groups, stresses and seeds are the cells' business,
# so that an alternative's runs pair with the profile's specimens and seeds.
OVERLAY_KEYS = {"main": {"run", "shear_by_group"}, "crushing": None}
# Rule names the per-alternative targets (sensitivity_NAME) must not take.
RESERVED = {"table", "claims", "manifest", "shear", "prepare", "summarise", "run_config"}
MATRIX_KINDS = ("main", "ensemble")
PREPARE_KEYS = ("seed", "axial_stress_kPa", "box", "specimen", "contact", "dynamics", "compression",
                "consolidation", "servo")
MANIFEST_KEYS = ("name", "kind", "group", "q0_MPa", "sigma_kPa", "seed", "shear_velocity_mm_s",
                 "velocity_factor", "inertial_mass_scaling", "alias_of", "state", "result", "summary")


class BadAlternative(ValueError):
    """An alternative file this code cannot use: the message names the file and the key."""


def cell_key(group: str, sigma) -> str:
    """A (group, stress) cell as the claims checker names it (claims.json `runs`)."""
    return f"{group}_s{float(sigma):g}"


def _strip(cfg: dict) -> dict:
    """A run config without its description, which names the profile and not the physics."""
    return {k: v for k, v in cfg.items() if k != "description"}


def _prepared(cfg: dict) -> dict:
    """What makes a specimen: the keys the engine compares between a state and the run that
    shears it (io/shear_config.cpp `prepare_mismatch`), the contact stiffness included, since
    the prepare itself runs at it."""
    return {k: cfg.get(k) for k in PREPARE_KEYS}


# ------------------------------------------------------------------ the files

def read(path: str) -> dict:
    """One alternative file, its structure checked (not its plan): a dict with `name`,
    `path` and the file's keys, cells normalised to a list of blocks."""
    name = os.path.splitext(os.path.basename(path))[0]
    try:
        with open(path, encoding="utf-8") as f:
            d = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as e:
        raise BadAlternative(f"{path}: {e}")
    if not isinstance(d, dict):
        raise BadAlternative(f"{path}: not a mapping of keys")
    if not NAME_RE.match(name) or name in RESERVED:
        raise BadAlternative(f"{path}: the name {name!r} must be a lowercase identifier and not one of "
                             f"{', '.join(sorted(RESERVED))} (it names the target sensitivity_{name})")
    extra = sorted(set(d) - TOP_KEYS)
    if extra:
        raise BadAlternative(f"{path}: {', '.join(extra)}: unknown key (known: {', '.join(sorted(TOP_KEYS))})")
    for k in ("profile", "label", "description"):
        if not isinstance(d.get(k), str) or not d[k].strip():
            raise BadAlternative(f"{path}: {k}: needs a text")
    if ("departure" in d) == ("reading" in d):
        raise BadAlternative(f"{path}: departure / reading: give exactly one (a departure's id in "
                             "config/departures.yaml, or the name of another reading of the paper)")
    if "departure" in d:
        if not isinstance(d["departure"], str) or not d["departure"]:
            raise BadAlternative(f"{path}: departure: needs the id of a departure in config/departures.yaml")
        if "claims" in d:
            raise BadAlternative(f"{path}: claims: a departure's claims are config/departures.yaml's; "
                                 "only a reading lists its own")
    else:
        if not isinstance(d["reading"], str) or not d["reading"].strip():
            raise BadAlternative(f"{path}: reading: needs a name")
        claims = d.get("claims")
        if not isinstance(claims, list) or not claims or any(c not in IDS for c in claims):
            raise BadAlternative(f"{path}: claims: a reading needs the list of claims it touches (C1–C14), "
                                 f"not {claims!r}")
    cells = d.get("cells")
    if not isinstance(cells, list) or not cells:
        raise BadAlternative(f"{path}: cells: needs a list of blocks {{groups: [...], axial_stresses_kPa: [...]}}")
    for i, b in enumerate(cells):
        if not isinstance(b, dict) or set(b) - CELL_KEYS:
            raise BadAlternative(f"{path}: cells[{i}]: a mapping of {', '.join(sorted(CELL_KEYS))} only")
        for k in CELL_KEYS & set(b):
            if not isinstance(b[k], list) or not b[k]:
                raise BadAlternative(f"{path}: cells[{i}].{k}: needs a list")
    over = d.get("overlay")
    if not isinstance(over, dict) or not over:
        raise BadAlternative(f"{path}: overlay: needs the engine keys the alternative changes")
    for k, v in over.items():
        if k not in OVERLAY_KEYS:
            raise BadAlternative(f"{path}: overlay.{k}: only {', '.join(OVERLAY_KEYS)} (the cells set the matrix)")
        if not isinstance(v, dict):
            raise BadAlternative(f"{path}: overlay.{k}: needs a mapping")
        allowed = OVERLAY_KEYS[k]
        if allowed is not None:
            bad = sorted(set(v) - allowed)
            if bad:
                raise BadAlternative(f"{path}: overlay.{k}.{bad[0]}: only {', '.join(sorted(allowed))} "
                                     "(groups, stresses and seeds are the cells')")
    return dict(d, name=name, path=path)


def discover(directory: str, profile: str) -> list[dict]:
    """The alternatives in `directory` whose `profile` is `profile`, by name."""
    if not os.path.isdir(directory):
        return []
    specs = [read(os.path.join(directory, f)) for f in sorted(os.listdir(directory)) if f.endswith(".yaml")]
    return [s for s in specs if s["profile"] == profile]


def touched_claims(spec: dict, departures: list[dict]) -> list[str]:
    """The claims an alternative touches: its departure's in config/departures.yaml (loaded
    by trust_table.load_departures, `claims: all` expanded), or its reading's own list."""
    if "reading" in spec:
        return list(spec["claims"])
    for e in departures:
        if e.get("id") == spec["departure"]:
            return list(e["claims"])
    known = ", ".join(str(e.get("id")) for e in departures)
    raise BadAlternative(f"{spec['path']}: departure: {spec['departure']!r} is no id in config/departures.yaml "
                         f"(known: {known})")


def departure_name(spec: dict, departures: list[dict]) -> str:
    """What the table calls the departure an alternative undoes (or its reading)."""
    if "reading" in spec:
        return spec["reading"]
    return next((e["name"] for e in departures if e.get("id") == spec["departure"]), spec["departure"])


def ordered(specs: list[dict], departures: list[dict]) -> list[dict]:
    """Columns in the order of config/departures.yaml (docs/protocol.md's table), readings after."""
    rank = {e.get("id"): i for i, e in enumerate(departures)}
    return sorted(specs, key=lambda s: (rank.get(s.get("departure"), len(rank)), s["name"]))


# ------------------------------------------------------------------ the plan

class Alternative:
    """One alternative planned against its profile: which cells it shears, from which specimens.

    runs: {name: plan entry} of the simulations it makes (results/<profile>/sensitivity/NAME/);
    every other cell of the profile's matrix stands with the profile's own run, either because
    the alternative's config is the same there (`cells_unchanged`, e.g. unbreakable runs under
    a crushing key) or because the alternative does not shear it (`cells_not_run`)."""

    def __init__(self, spec: dict, config: dict, profile_plan: Plan):
        self.spec, self.name, self.path = spec, spec["name"], spec["path"]
        self.profile_plan = profile_plan
        c = config
        groups, stresses = list(c["main"]["groups"]), list(c["main"]["axial_stresses_kPa"])
        wanted: set[tuple] = set()
        for i, b in enumerate(spec["cells"]):
            gs, ss = b.get("groups", groups), b.get("axial_stresses_kPa", stresses)
            bad = [str(g) for g in gs if g not in groups]
            if bad:
                raise BadAlternative(f"{self.path}: cells[{i}].groups: {', '.join(bad)} not in main.groups "
                                     f"of profile {c['profile']} ({', '.join(groups)})")
            bad = [str(s) for s in ss if s not in stresses]
            if bad:
                raise BadAlternative(f"{self.path}: cells[{i}].axial_stresses_kPa: {', '.join(bad)} not in "
                                     f"main.axial_stresses_kPa of profile {c['profile']}")
            wanted |= {(g, float(s)) for g in gs for s in ss}
        merged = deep_merge(c, spec["overlay"])
        merged["profile"] = f"{c['profile']}/sensitivity/{self.name}"
        # The profile's matrix only: its validation, rate, scaling and seed-scatter runs and a
        # study's variants are no cells of a claim.
        for k in ("validation", "rate", "scaling", "seeds"):
            merged[k] = {"enabled": False}
        for k in ("variants", "compare", "series", "trends"):
            merged.pop(k, None)
        try:
            self.plan = Plan(merged)
        except ValueError as e:
            raise BadAlternative(f"{self.path}: overlay: {e}") from None
        ours = {(e["group"], float(e["sigma_kPa"]), e["seed"]): e for e in self.plan.runs if e["kind"] in MATRIX_KINDS}
        theirs = {(e["group"], float(e["sigma_kPa"]), e["seed"]): e
                  for e in profile_plan.runs if e["kind"] in MATRIX_KINDS and e["alias_of"] is None}
        if set(ours) != set(theirs):
            raise BadAlternative(f"{self.path}: overlay: changes the profile's matrix (its cells and seeds are "
                                 "the profile's)")
        self.runs: dict[str, dict] = {}
        self.by_cell: dict[tuple, dict] = {}
        run_cells, unchanged, not_run = set(), set(), set()
        for key, e in ours.items():
            cell = cell_key(key[0], key[1])
            if _strip(e["config"]) == _strip(theirs[key]["config"]):
                unchanged.add(cell)
            elif (key[0], key[1]) in wanted:
                self.runs[e["name"]] = e
                self.by_cell[key] = e
                run_cells.add(cell)
            else:
                not_run.add(cell)
        if not self.runs:
            raise BadAlternative(f"{self.path}: cells: no run of these cells differs from profile "
                                 f"{c['profile']}'s: the alternative changes nothing")
        self.cells_run, self.cells_unchanged = sorted(run_cells), sorted(unchanged - run_cells)
        self.cells_not_run = sorted(not_run)
        # A specimen the profile prepared the same way is the profile's: a shear-stage change
        # reshears the profile's specimens (paired with its runs); another prepare is its own.
        ps = profile_plan.states
        self.own_states = sorted({e["state"] for e in self.runs.values() if e["state"] not in ps
                                  or _prepared(self.plan.states[e["state"]]) != _prepared(ps[e["state"]])})

    @property
    def root(self) -> str:
        return self.plan.root

    def state_path(self, state: str) -> str:
        return self.plan.state_path(state) if state in self.own_states else self.profile_plan.state_path(state)

    def run_config(self, name: str) -> dict:
        """Engine config of one of its specimens or runs."""
        if name in self.own_states:
            return self.plan.states[name]
        if name in self.runs:
            return self.runs[name]["config"]
        raise KeyError(f"sensitivity alternative {self.name}: no run or own specimen {name!r}")

    def summaries(self) -> list[str]:
        return [e["summary"] for e in self.runs.values()]

    def manifest_runs(self) -> list[dict]:
        """The profile's matrix (kinds main and ensemble) with this alternative's runs in place
        of the profile's in the cells it shears: every claim keeps its whole matrix."""
        out = []
        for m in self.profile_plan.manifest_runs():
            if m["kind"] not in MATRIX_KINDS:
                continue
            e = self.by_cell.get((m["group"], float(m["sigma_kPa"]), m["seed"]))
            if e is None:
                out.append(dict(m))
            else:
                out.append(dict({k: e[k] for k in MANIFEST_KEYS}, kind=m["kind"], alternative=self.name))
        return out

    def kept_summaries(self) -> list[str]:
        """The profile's summaries this alternative's manifest keeps."""
        return sorted({m["summary"] for m in self.manifest_runs() if "alternative" not in m})

    def block(self, departures: list[dict]) -> dict:
        """What the manifest says of the alternative (`sensitivity`), read by sensitivity_table.py."""
        s = self.spec
        return {"alternative": self.name, "profile": s["profile"], "departure": s.get("departure"),
                "reading": s.get("reading"), "name": departure_name(s, departures), "label": s["label"],
                "claims": touched_claims(s, departures), "file": s["path"],
                "cells_run": self.cells_run, "cells_unchanged": self.cells_unchanged,
                "cells_not_run": self.cells_not_run}


def engine_key_errors(spec: dict, keys: dict) -> list[str]:
    """Misspelt engine keys of an alternative's overlay, named by file and path."""
    over, where = spec["overlay"], f"{spec['path']}: overlay"
    errors = []
    main = over.get("main") or {}
    if "run" in main:
        errors += unknown_keys(main["run"], keys, f"{where}.main.run")
    for g, sh in (main.get("shear_by_group") or {}).items():
        errors += unknown_keys(sh, keys["shear"], f"{where}.main.shear_by_group.{g}")
    if "crushing" in over:
        errors += unknown_keys(over["crushing"], keys["crushing"], f"{where}.crushing")
    return errors


def plan_all(directory: str, config: dict, profile_plan: Plan, departures: list[dict],
             keys: dict | None = None, of: str | None = None) -> dict[str, Alternative]:
    """Every alternative of the profile `of` (default: the config's own), planned, in table order."""
    specs = ordered(discover(directory, of or config["profile"]), departures)
    out = {}
    for s in specs:
        touched_claims(s, departures)   # an unknown departure id stops here, naming the file
        if keys is not None:
            errors = engine_key_errors(s, keys)
            if errors:
                raise BadAlternative("; ".join(errors))
        out[s["name"]] = Alternative(s, copy.deepcopy(config), profile_plan)
    return out
