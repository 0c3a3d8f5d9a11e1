"""The run plan of a workflow profile: which specimens are prepared, which shear runs are
made, and the engine run config of each (keys: docs/shear.md, docs/pipeline.md).

Plain functions of the (validated, merged) Snakemake config, imported by the Snakefile and
by make_run_config.py / make_manifest.py, and tested without Snakemake
(tests/workflow/test_runs.py).

Names (docs/workflow.md):
  states   s{sigma}                 main specimen at one axial stress (main seed)
           s{sigma}_seed{n}         another seed's specimen (main.seeds, seed scatter)
           validation_s{sigma}      validation box
  runs     {group}_s{sigma}                     kind main (the main seed)
           {group}_s{sigma}_seed{n}             kind ensemble (the main matrix of seed n of main.seeds)
           (every run of a group on the main specimens takes main.shear_by_group's shear keys
           of that group over main.run's)
           validation_s{sigma}                  kind validation
           rate_{group}_s{sigma}_x{factor}[_seed{n}]  kind rate (factor 1 = the main run, if any)
           scaling_{group}_s{sigma}_off         kind scaling (on = the main run, if any)
           seed{n}_{group}_s{sigma}             kind seed (main seed = the main run, if any)
           {variant}_{group}_s{sigma}_seed{n}   kind variant: the main matrix of every seed with
                                                the engine keys of variants.{variant} (shear,
                                                crushing, output: the specimens are shared),
                                                for the main groups it lists in `groups` (all if
                                                it lists none)
A manifest entry whose run is the same simulation as a main run points at the main run's
files ("alias_of"); only distinct simulations are run.
"""
from __future__ import annotations

import copy
import json
import re

GROUP_RE = re.compile(r"^(unbreakable|q([0-9]+\.[0-9]{2}))$")
VARIANT_PLAN_KEYS = ("groups", "seeds")   # keys of a variant that shape the plan, not the engine config


def deep_merge(base: dict, over: dict) -> dict:
    """A new dict: base updated recursively by over (mappings merge, everything else replaces)."""
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = deep_merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def unknown_keys(cfg, keys, where: str) -> list[str]:
    """The keys of an engine run config (or part of one) that the engine does not know, as
    messages naming each by its path from `where`. `keys` is the engine's key tree
    (workflow/schemas/engine_keys.json); values are not checked here (the engine does)."""
    errors = []
    if isinstance(keys, dict) and isinstance(cfg, dict):
        for k, v in cfg.items():
            if k not in keys:
                errors.append(f"{where}.{k}: not an engine run key (known here: {', '.join(keys)}; docs/shear.md)")
            else:
                errors += unknown_keys(v, keys[k], f"{where}.{k}")
    elif isinstance(keys, list) and isinstance(cfg, list):
        for i, v in enumerate(cfg):
            errors += unknown_keys(v, keys[0], f"{where}[{i}]")
    return errors


def _check_group(name: str, group: str, cfg: dict) -> None:
    """The group name decides crushing.unbreakable: unbreakable runs leave it to the engine's
    default (true), breakable groups set false. A `run:` section or a variant that sets it
    otherwise would shear a group under the wrong name."""
    unbreakable = (cfg.get("crushing") or {}).get("unbreakable", True)
    if unbreakable != (group_q0(group) is None):
        raise ValueError(f"run {name}: crushing.unbreakable is {unbreakable} in a run of group {group!r}: the "
                         "group name decides it (leave crushing.unbreakable out of `run:` and the variants)")


def group_q0(group: str) -> float | None:
    """q0 [MPa] from a group name (`q3.00` -> 3.0), None for `unbreakable`."""
    m = GROUP_RE.match(group)
    if not m:
        raise ValueError(f"group name {group!r}: expected 'unbreakable' or 'q<MPa with two decimals>'")
    return None if m.group(2) is None else float(m.group(2))


def fmt_factor(f: float) -> str:
    return f"{f:g}"


def velocity_at_equal_inertial_number(v_ref: float, sigma_ref: float, sigma: float) -> float:
    """Shear velocity [mm/s] at axial stress sigma with the inertial number
    I = (v/h)·d·√(ρ/σ) of v_ref at sigma_ref (both kPa): v ∝ √σ, rounded to 0.1 mm/s so that
    the run configs carry a plain number."""
    return round(v_ref * (sigma / sigma_ref) ** 0.5, 1)


def _stress(s) -> str:
    return f"{s:g}"


class Plan:
    """states: {name: engine config}; runs: [entry], every manifest entry in order."""

    def __init__(self, config: dict):
        self.config = config
        self.profile = config["profile"]
        self.root = f"results/{self.profile}"
        self.states: dict[str, dict] = {}
        self.runs: list[dict] = []
        self._build()

    # -- paths ------------------------------------------------------------------------
    def state_path(self, name: str) -> str:
        return f"{self.root}/states/{name}.h5"

    def result_path(self, name: str) -> str:
        return f"{self.root}/runs/{name}.h5"

    def summary_path(self, name: str) -> str:
        return f"{self.root}/summaries/{name}.json"

    # -- configs ----------------------------------------------------------------------
    def _velocity_at(self, section: str, v: float, sigma) -> float:
        """A velocity [mm/s] given at the section's reference stress, at sigma (unchanged
        without main.inertial_number_reference_kPa)."""
        ref = self.config[section].get("inertial_number_reference_kPa")
        return v if ref is None else velocity_at_equal_inertial_number(v, float(ref), float(sigma))

    def _base(self, section: str, sigma, seed: int, description: str) -> dict:
        cfg = {"description": description, "seed": int(seed), "axial_stress_kPa": sigma}
        cfg = deep_merge(cfg, self.config[section].get("run", {}))
        if self.config[section].get("inertial_number_reference_kPa") is not None:
            shear = cfg.setdefault("shear", {})
            shear["velocity_mm_s"] = self._velocity_at(section, float(shear.get("velocity_mm_s", 50.0)), sigma)
        return cfg

    def _group_shear(self, group: str, sigma) -> dict:
        """main.shear_by_group's shear keys of a group, its velocity at sigma like
        main.run's (the specimens are shared: only the shear stage differs by group)."""
        over = copy.deepcopy((self.config["main"].get("shear_by_group") or {}).get(group) or {})
        if "velocity_mm_s" in over:
            over["velocity_mm_s"] = self._velocity_at("main", float(over["velocity_mm_s"]), sigma)
        return over

    def _crushing(self, group: str, scaling: bool | None = None) -> dict | None:
        q0 = group_q0(group)
        if q0 is None:
            return None
        c = {"unbreakable": False, "q0_MPa": q0}
        c.update(copy.deepcopy(self.config.get("crushing", {})))
        if scaling is not None:
            c["inertial_mass_scaling"] = bool(scaling)
        return c

    def _add_state(self, name: str, cfg: dict) -> str:
        if name in self.states and self.states[name] != cfg:
            raise ValueError(f"state {name}: two different prepare configs")
        self.states[name] = cfg
        return name

    def _main_state(self, sigma, seed: int) -> str:
        main_seed = int(self.config["seed"])
        name = f"s{_stress(sigma)}" if seed == main_seed else f"s{_stress(sigma)}_seed{seed}"
        desc = f"{self.profile}: specimen at {_stress(sigma)} kPa, seed {seed}"
        return self._add_state(name, self._base("main", sigma, seed, desc))

    def _shear_entry(self, name, kind, group, sigma, seed, factor=1.0, scaling=None) -> dict:
        state = self._main_state(sigma, seed)
        cfg = copy.deepcopy(self.states[state])
        over = self._group_shear(group, sigma)
        if over:
            cfg["shear"] = deep_merge(cfg.get("shear", {}), over)
        v0 = float(cfg.get("shear", {}).get("velocity_mm_s", 50.0))
        cfg["description"] = f"{self.profile}: {kind} run {name}"
        if factor != 1.0:
            cfg.setdefault("shear", {})["velocity_mm_s"] = v0 * factor
        crushing = self._crushing(group, scaling)
        if crushing is not None:
            cfg["crushing"] = crushing
        _check_group(name, group, cfg)
        return {
            "name": name, "kind": kind, "group": group, "q0_MPa": group_q0(group),
            "sigma_kPa": sigma, "seed": int(seed), "shear_velocity_mm_s": v0 * factor,
            "velocity_factor": factor,
            "inertial_mass_scaling": None if crushing is None else crushing.get("inertial_mass_scaling", True),
            "state": state, "config": cfg,
        }

    def _variant_entry(self, vname: str, over: dict, group: str, sigma, seed: int) -> dict:
        """A main-matrix run with a study's engine keys on top (protocol studies, docs/protocol.md);
        crushing keys are left out of unbreakable runs."""
        e = self._shear_entry(f"{vname}_{group}_s{_stress(sigma)}_seed{seed}", "variant", group, sigma, seed)
        keys = {k: v for k, v in over.items() if k != "crushing" or group_q0(group) is not None}
        e["config"] = deep_merge(e["config"], keys)
        _check_group(e["name"], group, e["config"])
        v = float(e["config"].get("shear", {}).get("velocity_mm_s", 50.0))
        e["velocity_factor"] = v / e["shear_velocity_mm_s"]
        e["shear_velocity_mm_s"] = v
        e["variant"] = vname
        return e

    def comparison_stems(self) -> list[str]:
        """Output stems B_vs_A of the profile's `compare` pairs [A, B]; A may be another
        study's table, PROFILE/TABLE, whose stem part is PROFILE.TABLE."""
        stems = []
        for a, b in self.config.get("compare") or []:
            if "/" in b:
                raise ValueError(f"compare [{a}, {b}]: only the first table may be another study's (PROFILE/TABLE)")
            stems.append(f"{b}_vs_{a.replace('/', '.')}")
        return stems

    def variant_summaries(self, table: str) -> list[str]:
        """Summaries of one protocol table: `ensemble` = the main matrix of every seed (kinds main
        and ensemble), else the runs of variants.<table> (aliases resolved)."""
        if table == "ensemble":
            return [e["summary"] for e in self.runs if e["kind"] in ("main", "ensemble")]
        if table not in (self.config.get("variants") or {}):
            raise ValueError(f"protocol table {table!r}: not 'ensemble' and not a variant of profile {self.profile}")
        return [e["summary"] for e in self.runs if e.get("variant") == table]

    def _add(self, entry: dict, alias_of: str | None = None) -> None:
        run = alias_of or entry["name"]
        entry["alias_of"] = alias_of
        entry["result"] = self.result_path(run)
        entry["summary"] = self.summary_path(run)
        self.runs.append(entry)

    def main_seeds(self) -> list[int]:
        """Seeds of the main matrix: main.seeds, else [seed]. The main seed (kind main) is
        `seed` if listed, else the first; each seed shears every group at one stress from its
        own specimen, so that the claims compare groups within a seed (analysis/claims)."""
        return [int(n) for n in self.config["main"].get("seeds") or [self.config["seed"]]]

    def group_seeds(self, primary: int) -> dict[str, list[int]]:
        """Each main group's seeds: main.seeds_by_group's subset, else every main seed."""
        seeds = self.main_seeds()
        by = self.config["main"].get("seeds_by_group") or {}
        out = {}
        for group in self.config["main"]["groups"]:
            gs = [int(n) for n in by.get(group, seeds)]
            unknown = [str(n) for n in gs if n not in seeds]
            if unknown:
                raise ValueError(f"main.seeds_by_group.{group}: {', '.join(unknown)} not in main.seeds "
                                 f"({', '.join(map(str, seeds))})")
            if primary not in gs:
                raise ValueError(f"main.seeds_by_group.{group}: lacks the main seed {primary} "
                                 "(the figures of one specimen show every group)")
            out[group] = gs
        extra = sorted(set(by) - set(self.config["main"]["groups"]))
        if extra:
            raise ValueError(f"main.seeds_by_group: {', '.join(extra)} not in main.groups")
        return out

    def _check_shear_by_group(self) -> None:
        extra = sorted(set(self.config["main"].get("shear_by_group") or {}) - set(self.config["main"]["groups"]))
        if extra:
            raise ValueError(f"main.shear_by_group: {', '.join(extra)} not in main.groups")

    def _build(self) -> None:
        c = self.config
        seed = int(c["seed"])
        seeds = self.main_seeds()
        primary = seed if seed in seeds else seeds[0]
        main = {}
        group_seeds = self.group_seeds(primary)
        self._check_shear_by_group()
        for n in [primary] + [n for n in seeds if n != primary]:
            for sigma in c["main"]["axial_stresses_kPa"]:
                for group in c["main"]["groups"]:
                    if n not in group_seeds[group]:
                        continue
                    name = f"{group}_s{_stress(sigma)}" + ("" if n == primary else f"_seed{n}")
                    e = self._shear_entry(name, "main" if n == primary else "ensemble", group, sigma, n)
                    main[(group, sigma, n)] = e
                    self._add(e)

        def alias(group, sigma, s, e):
            """The main run's name if e is the same simulation, else None."""
            m = main.get((group, sigma, s))
            return m["name"] if m is not None and m["config"] | {"description": ""} == e["config"] | {"description": ""} else None

        v = c.get("validation", {})
        if v.get("enabled", False):
            for sigma in v["axial_stresses_kPa"]:
                name = f"validation_s{_stress(sigma)}"
                cfg = self._base("validation", sigma, seed, f"{self.profile}: validation box at {_stress(sigma)} kPa")
                self._add_state(name, cfg)
                self._add({"name": name, "kind": "validation", "group": "validation", "q0_MPa": None,
                           "sigma_kPa": sigma, "seed": seed,
                           "shear_velocity_mm_s": float(cfg.get("shear", {}).get("velocity_mm_s", 50.0)),
                           "velocity_factor": 1.0, "inertial_mass_scaling": None,
                           "state": name, "config": cfg})

        # A variant run that is the same simulation as the main run or as an earlier variant's
        # (e.g. variants that differ only in crushing keys, for the unbreakable group) is an alias.
        variant_runs: dict[tuple, str] = {}
        for vname, over in (c.get("variants") or {}).items():
            groups = over.get("groups") or c["main"]["groups"]
            vseeds = [int(n) for n in over.get("seeds") or seeds]
            over = {k: v for k, v in over.items() if k not in VARIANT_PLAN_KEYS}
            unknown = [g for g in groups if g not in c["main"]["groups"]]
            if unknown:
                raise ValueError(f"variants.{vname}.groups: {', '.join(unknown)} not in main.groups "
                                 f"({', '.join(c['main']['groups'])}): a variant shears the main specimens")
            unknown = [str(n) for n in vseeds if n not in seeds]
            if unknown:
                raise ValueError(f"variants.{vname}.seeds: {', '.join(unknown)} not in main.seeds "
                                 f"({', '.join(map(str, seeds))}): a variant shears the main specimens")
            for n in [n for n in seeds if n in vseeds]:
                for sigma in c["main"]["axial_stresses_kPa"]:
                    for group in [g for g in c["main"]["groups"] if g in groups]:
                        e = self._variant_entry(vname, over, group, sigma, n)
                        key = (e["state"], json.dumps(e["config"] | {"description": ""}, sort_keys=True))
                        same = alias(group, sigma, n, e) or variant_runs.get(key)
                        self._add(e, same)
                        variant_runs.setdefault(key, same or e["name"])

        r = c.get("rate", {})
        if r.get("enabled", False):
            sigma = r["axial_stress_kPa"]
            rseeds = [int(n) for n in r.get("seeds") or [primary]]
            unknown = [str(n) for n in rseeds if n not in seeds]
            if unknown:
                raise ValueError(f"rate.seeds: {', '.join(unknown)} not in main.seeds "
                                 f"({', '.join(map(str, seeds))}): the rate test shears the main specimens")
            for n in rseeds:
                for group in r["groups"]:
                    for f in r["factors"]:
                        name = f"rate_{group}_s{_stress(sigma)}_x{fmt_factor(f)}" + ("" if n == primary else f"_seed{n}")
                        e = self._shear_entry(name, "rate", group, sigma, n, factor=float(f))
                        self._add(e, alias(group, sigma, n, e))

        s = c.get("scaling", {})
        if s.get("enabled", False):
            group, sigma = s["group"], s["axial_stress_kPa"]
            if group_q0(group) is None:
                raise ValueError("scaling.group must be a breakable group")
            on = self._shear_entry(f"scaling_{group}_s{_stress(sigma)}_on", "scaling", group, sigma, seed, scaling=True)
            self._add(on, alias(group, sigma, seed, on))
            off = self._shear_entry(f"scaling_{group}_s{_stress(sigma)}_off", "scaling", group, sigma, seed, scaling=False)
            self._add(off, alias(group, sigma, seed, off))

        sd = c.get("seeds", {})
        if sd.get("enabled", False):
            for sigma in sd["axial_stresses_kPa"]:
                for group in sd["groups"]:
                    for n in sd["seeds"]:
                        e = self._shear_entry(f"seed{n}_{group}_s{_stress(sigma)}", "seed", group, sigma, int(n))
                        self._add(e, alias(group, sigma, int(n), e))

        names = [e["name"] for e in self.runs]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise ValueError(f"run names used twice: {sorted(dup)}")

    # -- views ------------------------------------------------------------------------
    def simulations(self) -> list[dict]:
        """The entries that are run (not aliases), one per result file."""
        return [e for e in self.runs if e["alias_of"] is None]

    def simulation(self, name: str) -> dict:
        for e in self.simulations():
            if e["name"] == name:
                return e
        raise KeyError(f"no shear run named {name!r} in profile {self.profile}")

    def run_config(self, name: str) -> dict:
        """Engine config of a state (prepare) or a run (shear) by name."""
        if name in self.states:
            return self.states[name]
        return self.simulation(name)["config"]

    def engine_key_errors(self, keys: dict) -> list[str]:
        """Misspelt engine keys: in the profile's sections that become run configs (named as
        in the profile, e.g. main.run.box.widht_mm), else in any planned run config."""
        c = self.config
        errors = []
        for section in ("main", "validation"):
            if isinstance(c.get(section), dict) and "run" in c[section]:
                errors += unknown_keys(c[section]["run"], keys, f"{section}.run")
        errors += unknown_keys(c.get("crushing", {}), keys["crushing"], "crushing")
        for group, over in ((c.get("main") or {}).get("shear_by_group") or {}).items():
            errors += unknown_keys(over, keys["shear"], f"main.shear_by_group.{group}")
        for vname, over in (c.get("variants") or {}).items():
            errors += unknown_keys({k: v for k, v in over.items() if k not in VARIANT_PLAN_KEYS}, keys,
                                   f"variants.{vname}")
        if errors:
            return errors
        for name, cfg in list(self.states.items()) + [(e["name"], e["config"]) for e in self.simulations()]:
            errors += unknown_keys(cfg, keys, f"run config {name}")
        return errors

    def manifest_runs(self) -> list[dict]:
        keys = ("name", "kind", "group", "q0_MPa", "sigma_kPa", "seed", "shear_velocity_mm_s",
                "velocity_factor", "inertial_mass_scaling", "alias_of", "state", "result", "summary")
        return [{k: e[k] for k in keys} for e in self.runs]
