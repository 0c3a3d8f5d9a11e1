"""The run plan (workflow/scripts/runs.py) of the paper profile and the overlays."""
import copy
from pathlib import Path

import pytest
import yaml

from runs import Plan, deep_merge, group_q0

REPO = Path(__file__).resolve().parents[2]


def load(*overlays):
    cfg = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    for o in overlays:
        cfg = deep_merge(cfg, yaml.safe_load((REPO / "config" / "profiles" / f"{o}.yaml").read_text()))
    return cfg


def test_deep_merge_merges_mappings_and_replaces_lists():
    a = {"x": {"y": 1, "z": [1, 2]}, "k": 1}
    b = {"x": {"z": [3]}, "n": 2}
    assert deep_merge(a, b) == {"x": {"y": 1, "z": [3]}, "k": 1, "n": 2}
    assert a == {"x": {"y": 1, "z": [1, 2]}, "k": 1}


def test_group_names():
    assert group_q0("unbreakable") is None
    assert group_q0("q3.75") == 3.75
    with pytest.raises(ValueError):
        group_q0("q3.7")


def test_paper_matrix():
    plan = Plan(load())
    main = [e for e in plan.runs if e["kind"] == "main"]
    assert len(main) == 24
    assert {e["group"] for e in main} == {"unbreakable", "q3.00", "q3.75", "q4.50", "q5.00", "q5.50"}
    # one specimen per axial stress, shared by every group at that stress
    assert {e["state"] for e in main} == {"s150", "s200", "s250", "s300"}
    by_state = {}
    for e in main:
        by_state.setdefault(e["state"], set()).add(e["group"])
    assert all(len(g) == 6 for g in by_state.values())
    e = next(e for e in main if e["name"] == "q3.00_s250")
    assert e["config"]["crushing"]["q0_MPa"] == 3.0 and e["config"]["crushing"]["unbreakable"] is False
    assert e["config"]["axial_stress_kPa"] == 250 and e["shear_velocity_mm_s"] == 12.5
    assert e["result"] == "results/paper/runs/q3.00_s250.h5"
    assert e["summary"] == "results/paper/summaries/q3.00_s250.json"
    u = next(e for e in main if e["name"] == "unbreakable_s150")
    assert "crushing" not in u["config"] and u["q0_MPa"] is None


def test_prepare_keys_equal_within_a_state():
    """The engine refuses a state prepared with other specimen/consolidation settings."""
    plan = Plan(load())
    keys = ["seed", "axial_stress_kPa", "box", "specimen", "contact", "dynamics", "compression",
            "consolidation", "servo"]
    for e in plan.simulations():
        st = plan.states[e["state"]]
        for k in keys:
            assert e["config"].get(k) == st.get(k), (e["name"], k)
        assert e["config"]["shear"]["displacement_mm"] == st["shear"]["displacement_mm"]


def test_rate_and_scaling_runs_and_aliases():
    plan = Plan(load())
    rate = [e for e in plan.runs if e["kind"] == "rate"]
    assert len(rate) == 6
    x1 = [e for e in rate if e["velocity_factor"] == 1.0]
    assert {e["alias_of"] for e in x1} == {"q3.00_s150", "unbreakable_s150"}
    half = next(e for e in rate if e["name"] == "rate_q3.00_s150_x0.5")
    assert half["alias_of"] is None and half["config"]["shear"]["velocity_mm_s"] == 6.25
    assert half["state"] == "s150"
    sc = {e["name"]: e for e in plan.runs if e["kind"] == "scaling"}
    assert sc["scaling_q3.00_s150_on"]["alias_of"] == "q3.00_s150"
    assert sc["scaling_q3.00_s150_off"]["config"]["crushing"]["inertial_mass_scaling"] is False
    seeds = [e for e in plan.runs if e["kind"] == "seed"]
    assert len(seeds) == 12
    assert {e["state"] for e in seeds} == {"s150", "s300", "s150_seed2", "s150_seed3", "s300_seed2", "s300_seed3"}
    assert all(e["alias_of"] for e in seeds if e["seed"] == 1)
    # distinct simulations: 24 main + 3 validation + 4 rate + 1 scaling + 8 seed
    assert len(plan.simulations()) == 40
    assert len(plan.states) == 4 + 3 + 4


def test_validation_runs():
    plan = Plan(load())
    v = [e for e in plan.runs if e["kind"] == "validation"]
    assert [e["sigma_kPa"] for e in v] == [100, 200, 300]
    c = v[0]["config"]
    assert c["box"] == {"width_mm": 500, "height_mm": 300}
    assert c["specimen"]["gradation"][0] == {"size_mm": 45, "percent_passing": 100}
    assert c["shear"]["displacement_mm"] == 50


@pytest.mark.parametrize("overlay", ["smoke", "default"])
def test_overlays(overlay):
    base = Plan(load())
    plan = Plan(load(overlay))
    assert plan.profile == overlay
    assert plan.root == f"results/{overlay}"
    # every figure and the claims need the full matrix
    assert len([e for e in plan.runs if e["kind"] == "main"]) == 24
    # the physics stays: contact law, density, porosity, particle size as in the paper profile,
    # but for the stiffness scale, a declared departure with its ensemble test (docs/protocol.md)
    for a, b in zip(base.simulations(), plan.simulations()):
        if a["kind"] == "main":
            contact = dict(b["config"].get("contact") or {})
            # the default profile's x 0.1 is declared in docs/protocol.md, section 5, and tested
            # in docs/notebook/study_stiffness.md
            assert contact.pop("stiffness_scale", 1.0) == {"smoke": 1.0, "default": 0.1}[overlay]
            assert (a["config"].get("contact") or {}) == contact
            assert a["config"].get("dynamics") == b["config"].get("dynamics")
            assert a["config"]["specimen"] == b["config"]["specimen"]


def test_duplicate_names_rejected():
    cfg = load()
    cfg = copy.deepcopy(cfg)
    cfg["main"]["axial_stresses_kPa"] = [150, 150.0]
    with pytest.raises(ValueError):
        Plan(cfg)


def test_main_seeds_build_one_matrix_per_seed_each_from_its_own_specimens():
    cfg = copy.deepcopy(load())
    cfg["main"]["seeds"] = [1, 2, 3]
    plan = Plan(cfg)
    main = [e for e in plan.runs if e["kind"] == "main"]
    ens = [e for e in plan.runs if e["kind"] == "ensemble"]
    assert len(main) == 24 and len(ens) == 48 and {e["seed"] for e in main} == {1}
    for e in main + ens:
        # every group at one stress of one seed shears that seed's specimen at that stress
        want = f"s{e['sigma_kPa']:g}" + ("" if e["seed"] == 1 else f"_seed{e['seed']}")
        assert e["state"] == want and plan.states[want]["seed"] == e["seed"]
        assert e["config"]["seed"] == e["seed"]
    assert next(e for e in ens if e["name"] == "q3.00_s150_seed2")["state"] == "s150_seed2"
    # the seed-scatter runs are now the same simulations as the ensemble's: aliases, not reruns
    seeds = [e for e in plan.runs if e["kind"] == "seed"]
    assert seeds and all(e["alias_of"] for e in seeds)
    assert next(e for e in seeds if e["name"] == "seed3_q3.00_s300")["alias_of"] == "q3.00_s300_seed3"


def test_main_seeds_default_to_seed_and_a_second_seed_adds_a_matrix():
    assert Plan(load()).main_seeds() == [1]
    cfg = copy.deepcopy(load())
    del cfg["main"]["seeds"]
    assert Plan(cfg).main_seeds() == [1]
    two = copy.deepcopy(load("smoke"))
    two["main"]["seeds"] = [1, 2]
    smoke = Plan(two)
    assert smoke.main_seeds() == [1, 2]
    assert len([e for e in smoke.runs if e["kind"] == "ensemble"]) == 24
    assert Plan(load("default")).main_seeds() == [1, 2, 3]


def test_seeds_by_group_shears_a_group_on_fewer_specimens():
    cfg = copy.deepcopy(load())
    cfg["main"]["seeds"] = [1, 2, 3]
    cfg["main"]["seeds_by_group"] = {"q3.75": [1, 2], "q4.50": [1, 2]}
    plan = Plan(cfg)
    cells = {(e["group"], e["sigma_kPa"], e["seed"]) for e in plan.runs if e["kind"] in ("main", "ensemble")}
    assert len(cells) == 3 * 24 - 2 * 4
    assert not any(g in ("q3.75", "q4.50") and n == 3 for g, _, n in cells)
    assert {(g, n) for g, _, n in cells if g == "q5.50"} == {("q5.50", 1), ("q5.50", 2), ("q5.50", 3)}
    # seed 3 still prepares its specimens for the other groups
    assert {e["state"] for e in plan.runs if e["seed"] == 3} == {f"s{s}_seed3" for s in (150, 200, 250, 300)}
    for bad, why in [({"q3.75": [2, 3]}, "lacks the main seed 1"), ({"q3.75": [1, 4]}, "4 not in main.seeds"),
                     ({"q9.99": [1]}, "q9.99 not in main.groups")]:
        cfg["main"]["seeds_by_group"] = bad
        with pytest.raises(ValueError, match=f"main.seeds_by_group.*{why}"):
            Plan(cfg)


def test_shear_by_group_gives_one_group_its_own_shear_on_the_shared_specimens():
    base = load("default")
    cfg = copy.deepcopy(base)
    cfg["main"]["shear_by_group"] = {"q3.00": {"velocity_mm_s": 100}}
    cfg["rate"] = {"enabled": True, "groups": ["q3.00", "q5.50"], "axial_stress_kPa": 150, "factors": [0.5, 1.0]}
    plan, ref = Plan(cfg), Plan(base)
    # the specimens do not change: same states, same prepare configs
    assert plan.states == ref.states
    v = {(e["group"], e["sigma_kPa"], e["kind"], e["velocity_factor"]): e for e in plan.runs if e["alias_of"] is None}
    for sigma in (150, 200, 250, 300):
        e = v[("q3.00", sigma, "main", 1.0)]
        # given at the reference stress (250 kPa) and held at the same inertial number: 100 * sqrt(sigma/250)
        expect = round(100 * (sigma / 250) ** 0.5, 1)
        assert e["config"]["shear"]["velocity_mm_s"] == e["shear_velocity_mm_s"] == expect
        other = v[("q5.50", sigma, "main", 1.0)]
        assert other["config"] == next(r for r in ref.runs if r["name"] == other["name"])["config"]
        assert other["shear_velocity_mm_s"] == round(200 * (sigma / 250) ** 0.5, 1)
        # the rest of the shear section is main.run's
        assert {k: x for k, x in e["config"]["shear"].items() if k != "velocity_mm_s"} == \
            {k: x for k, x in other["config"]["shear"].items() if k != "velocity_mm_s"}
    # every seed's run of the group takes it, and the rate test scales the group's own velocity
    assert all(e["shear_velocity_mm_s"] == round(100 * (e["sigma_kPa"] / 250) ** 0.5, 1)
               for e in plan.runs if e["group"] == "q3.00" and e["kind"] in ("main", "ensemble"))
    half = v[("q3.00", 150, "rate", 0.5)]
    assert half["config"]["shear"]["velocity_mm_s"] == half["shear_velocity_mm_s"] == 0.5 * round(100 * (150 / 250) ** 0.5, 1)
    assert next(e for e in plan.runs if e["name"] == "rate_q3.00_s150_x1")["alias_of"] == "q3.00_s150"
    cfg["main"]["shear_by_group"] = {"q9.99": {"velocity_mm_s": 100}}
    with pytest.raises(ValueError, match="main.shear_by_group: q9.99 not in main.groups"):
        Plan(cfg)


def test_the_rate_test_shears_each_listed_seed_and_aliases_the_main_runs():
    cfg = copy.deepcopy(load())
    cfg["main"]["seeds"] = [1, 2, 3]
    cfg["rate"] = {"enabled": True, "groups": ["unbreakable"], "axial_stress_kPa": 250,
                   "factors": [0.5, 1.0], "seeds": [1, 3]}
    plan = Plan(cfg)
    rate = {e["name"]: e for e in plan.runs if e["kind"] == "rate"}
    assert sorted(rate) == ["rate_unbreakable_s250_x0.5", "rate_unbreakable_s250_x0.5_seed3",
                            "rate_unbreakable_s250_x1", "rate_unbreakable_s250_x1_seed3"]
    # factor 1 is the main matrix's run of that seed; factor 0.5 its specimen at half the velocity
    assert rate["rate_unbreakable_s250_x1"]["alias_of"] == "unbreakable_s250"
    assert rate["rate_unbreakable_s250_x1_seed3"]["alias_of"] == "unbreakable_s250_seed3"
    slow = rate["rate_unbreakable_s250_x0.5_seed3"]
    assert slow["alias_of"] is None and slow["seed"] == 3 and slow["state"] == "s250_seed3"
    assert slow["config"]["shear"]["velocity_mm_s"] == 0.5 * rate["rate_unbreakable_s250_x1_seed3"]["config"]["shear"]["velocity_mm_s"]
    cfg["rate"]["seeds"] = [4]
    with pytest.raises(ValueError, match="rate.seeds: 4 not in main.seeds"):
        Plan(cfg)


def test_variants_share_the_specimens_and_alias_the_identical_run():
    cfg = load("study_start")
    plan = Plan(cfg)
    var = [e for e in plan.runs if e["kind"] == "variant"]
    assert [e["name"] for e in var] == [f"start0_q5.50_s300_seed{n}" for n in (1, 2, 3)]
    main = {e["seed"]: e for e in plan.runs if e["kind"] in ("main", "ensemble")}
    for e in var:
        assert e["state"] == main[e["seed"]]["state"]               # same specimen, no new prepare
        assert e["config"]["shear"]["ramp_mm"] == 0
        assert e["config"]["crushing"]["q0_MPa"] == 5.5
        assert {k: v for k, v in e["config"].items() if k not in ("shear", "description")} == \
            {k: v for k, v in main[e["seed"]]["config"].items() if k not in ("shear", "description")}
    assert len(plan.states) == 3
    assert plan.variant_summaries("start0") == [e["summary"] for e in var]
    assert len(plan.variant_summaries("ensemble")) == 3
    with pytest.raises(ValueError, match="not a variant"):
        plan.variant_summaries("start9")
    # a variant that changes nothing is the main run itself (an alias, not a second run)
    cfg2 = copy.deepcopy(cfg)
    cfg2["variants"]["same"] = {"shear": {"ramp_mm": 0.5}}
    plan2 = Plan(cfg2)
    same = [e for e in plan2.runs if e.get("variant") == "same"]
    assert all(e["alias_of"] == main[e["seed"]]["name"] for e in same)
    assert plan2.variant_summaries("same") == [main[n]["summary"] for n in (1, 2, 3)]


def test_variants_that_differ_only_in_crushing_share_their_unbreakable_runs():
    cfg = copy.deepcopy(load("study_scatter"))
    cfg["variants"] = {"g1": {"shear": {"displacement_mm": 4.0}},
                       "g2": {"shear": {"displacement_mm": 4.0}, "crushing": {"growth_ms": 6.0}}}
    plan = Plan(cfg)
    by = {(e["variant"], e["group"], e["seed"]): e for e in plan.runs if e.get("variant")}
    for n in range(1, 6):
        assert by[("g1", "unbreakable", n)]["alias_of"] is None                 # run once ...
        assert by[("g2", "unbreakable", n)]["alias_of"] == by[("g1", "unbreakable", n)]["name"]  # ... shared
        assert by[("g2", "q5.50", n)]["alias_of"] is None                       # growth differs: a run
        assert by[("g2", "q5.50", n)]["config"]["crushing"]["growth_ms"] == 6.0
    assert by[("g1", "unbreakable", 1)]["summary"] in plan.variant_summaries("g2")


def test_a_variant_may_shear_a_subset_of_the_main_groups():
    cfg = copy.deepcopy(load("study_scatter"))
    cfg["variants"] = {"g1": {"groups": ["q5.50"], "crushing": {"growth_ms": 6.0}}}
    plan = Plan(cfg)
    var = [e for e in plan.runs if e.get("variant") == "g1"]
    assert [(e["group"], e["seed"]) for e in var] == [("q5.50", n) for n in range(1, 6)]
    assert all("groups" not in e["config"] for e in var)
    import json
    keys = json.loads((REPO / "workflow" / "schemas" / "engine_keys.json").read_text())
    assert plan.engine_key_errors(keys) == []
    cfg["variants"]["g1"]["groups"] = ["q3.00"]
    with pytest.raises(ValueError, match=r"variants\.g1\.groups: q3\.00 not in main\.groups"):
        Plan(cfg)


def test_the_inertial_number_reference_holds_the_inertial_number_across_stresses():
    cfg = copy.deepcopy(load("default"))
    cfg["main"]["run"].setdefault("shear", {})["velocity_mm_s"] = 200.0
    cfg["main"]["inertial_number_reference_kPa"] = 250
    cfg["rate"] = {"enabled": True, "groups": ["unbreakable"], "axial_stress_kPa": 150, "factors": [0.5, 1.0]}
    plan = Plan(cfg)
    v = {(e["kind"], e["sigma_kPa"], e["velocity_factor"]): e["config"]["shear"]["velocity_mm_s"]
         for e in plan.runs if e["kind"] in ("main", "rate")}
    assert v[("main", 250, 1.0)] == 200.0
    assert v[("main", 150, 1.0)] == 154.9 and v[("main", 300, 1.0)] == 219.1   # 200·√(σ/250), 0.1 mm/s
    for sigma in cfg["main"]["axial_stresses_kPa"]:       # v/√σ, i.e. I at equal h, d and ρ
        assert v[("main", sigma, 1.0)] / sigma ** 0.5 == pytest.approx(200.0 / 250 ** 0.5, rel=1e-3)
    assert v[("rate", 150, 0.5)] == pytest.approx(0.5 * 154.9)                  # a rate factor on top
    assert all(e["shear_velocity_mm_s"] == e["config"]["shear"]["velocity_mm_s"] for e in plan.runs
               if e["kind"] == "main")
    del cfg["main"]["inertial_number_reference_kPa"]
    assert {e["config"]["shear"]["velocity_mm_s"] for e in Plan(cfg).runs if e["kind"] == "main"} == {200.0}


def test_a_variant_may_shear_a_subset_of_the_main_seeds():
    cfg = copy.deepcopy(load("study_scatter"))
    cfg["variants"] = {"c1": {"groups": ["q5.50"], "seeds": [4, 2], "crushing": {"d_lim_mm": 1.0}}}
    plan = Plan(cfg)
    var = [e for e in plan.runs if e.get("variant") == "c1"]
    assert [(e["group"], e["seed"]) for e in var] == [("q5.50", 2), ("q5.50", 4)]   # main's order
    assert all(e["state"] == f"s250_seed{e['seed']}" for e in var)                  # main's specimens
    assert all("seeds" not in e["config"] for e in var)
    assert len(plan.variant_summaries("c1")) == 2
    cfg["variants"]["c1"]["seeds"] = [2, 6]
    with pytest.raises(ValueError, match=r"variants\.c1\.seeds: 6 not in main\.seeds"):
        Plan(cfg)


def test_variant_crushing_keys_skip_unbreakable_runs_and_typos_are_named():
    cfg = load("study_scatter")
    plan = Plan(cfg)
    unb = [e for e in plan.runs if e.get("variant") == "start0" and e["group"] == "unbreakable"]
    assert len(unb) == 5 and all("crushing" not in e["config"] for e in unb)
    cfg["variants"]["start0"]["shear"]["ramp_m"] = 0
    import json
    keys = json.loads((REPO / "workflow" / "schemas" / "engine_keys.json").read_text())
    errs = Plan(cfg).engine_key_errors(keys)
    assert any(e.startswith("variants.start0.shear.ramp_m:") for e in errs)


@pytest.mark.parametrize("where, group", [("run", "unbreakable"), ("variant", "q5.50")])
def test_the_group_name_decides_unbreakable(where, group):
    """Unbreakable runs leave crushing.unbreakable to the engine's default (true), breakable
    groups set false; a `run:` section or a variant that says otherwise is refused."""
    cfg = load()
    plan = Plan(cfg)
    for e in plan.runs:
        assert (e["config"].get("crushing") or {}).get("unbreakable", True) == (e.get("q0_MPa") is None)
    if where == "run":
        cfg = copy.deepcopy(load())
        cfg["main"]["run"]["crushing"] = {"unbreakable": False}
    else:
        cfg = copy.deepcopy(load("study_start"))
        cfg["variants"]["start0"]["crushing"] = {"unbreakable": True}
    with pytest.raises(ValueError, match=f"group '{group}': the group name decides it"):
        Plan(cfg)
