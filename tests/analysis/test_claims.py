"""The claims checker on synthetic summaries: a world built to pass every claim, and one
mutation per claim (or per part of a claim) built to fail it; missing runs → not evaluable."""
from __future__ import annotations

import json

import numpy as np
import pytest

import synthetic_runs as synth
from synthetic_runs import D, U, find, world
from analysis import claims
from analysis.claims import check, load_config, order_violations

CFG = load_config()
IDS = [f"C{i}" for i in range(1, 15)]


def verdicts(runs, cfg=CFG):
    return {e["id"]: e for e in check(runs, cfg)["claims"]}


def test_config_has_every_threshold_the_checker_reads():
    for key in ("C3", "C4", "C5", "C9", "C11", "C12", "C13", "C14"):
        assert key in CFG
    assert CFG["C3"]["uncrushed_min"] == 0.9 and CFG["tolerances"]["about_rel"] == 0.5


def test_passing_world_passes_every_claim():
    v = verdicts(world())
    assert {k: e["verdict"] for k, e in v.items()} == {k: "pass" for k in IDS}
    # every entry carries the paper's words and a figure of SPEC §3
    for e in v.values():
        assert e["paper_words"] and e["figures"][0].startswith("fig")


# ------------------------------------------------------------------ one failure per claim
def _set_curve_events(r, final):
    r.s["crushing"]["events"] = final
    r.s["curves"]["crush_events_total"] = (np.minimum(np.asarray(r.s["curves"]["crush_events_total"]), final)).tolist()


def m_c1_displacement(runs):
    r = find(runs, "q3.75", 250.0)
    tot = np.asarray(r.s["curves"]["crush_events_total"])
    half = np.searchsorted(U, D / 2)
    tot[half:] = tot[half]            # no crushing in the second half
    r.s["curves"]["crush_events_total"] = tot.tolist()


def m_c1_stress(runs):
    # q3.75 crushes less at 300 than at 250 kPa (curve kept growing with displacement)
    r, lower = find(runs, "q3.75", 300.0), find(runs, "q3.75", 250.0)
    n = lower.s["crushing"]["events"] // 2
    r.s["crushing"]["events"] = n
    r.s["curves"]["crush_events_total"] = np.round(np.linspace(0, n, len(U))).astype(int).tolist()


def m_c2(runs):
    find(runs, "q5.50", 200.0).s["crushing"]["events"] = find(runs, "q4.50", 200.0).s["crushing"]["events"] * 2


def m_c3(runs):
    find(runs, "q5.00", 300.0).s["crushing"]["crushed_fraction"] = 0.15


def m_c4_almost_all(runs):
    find(runs, "q3.00", 250.0).s["crushing"]["crushed_fraction"] = 0.6


def m_c4_twice(runs):
    find(runs, "q3.00", 250.0).s["crushing"]["crushed_twice_fraction"] = 0.45


def m_c4_more(runs):
    find(runs, "q3.00", 300.0).s["crushing"]["crushed_twice_fraction"] = 0.15


def m_c5_early(runs):
    r = find(runs, "q3.00", 200.0)
    r.s["curves"]["shear_stress_Pa"] = (0.8 * np.asarray(r.s["curves"]["shear_stress_Pa"])).tolist()


def m_c5_order(runs):
    # the strongest group's curve leaves the reference earliest (its own onset moved too)
    r = find(runs, "q5.50", 250.0)
    weak = find(runs, "q3.00", 250.0)
    on = weak.s["crushing"]["onset_displacement_m"] - 0.5e-3
    ref = np.asarray(find(runs, "unbreakable", 250.0).s["curves"]["shear_stress_Pa"])
    tau = np.where(U > on, ref[np.searchsorted(U, on)] * 0.7, ref)
    r.s["curves"]["shear_stress_Pa"] = tau.tolist()
    r.s["crushing"]["onset_displacement_m"] = on


def m_c5_where(runs):
    # crushing reported long before the curve separates
    find(runs, "q4.50", 150.0).s["crushing"]["onset_displacement_m"] = 0.2e-3


def m_c6(runs):
    r = find(runs, "q5.50", 200.0)
    r.s["peak"]["tau_Pa"] = find(runs, "unbreakable", 200.0).s["peak"]["tau_Pa"] * 1.1


def m_c7(runs):
    find(runs, "q4.50", 250.0).s["peak"]["displacement_m"] = 15e-3


def m_c8(runs):
    find(runs, "q3.75", 300.0).s["crushing"]["onset_displacement_m"] = 5e-3


def m_c8_tied(runs):
    # every onset at the first step (particles above their strength when shear starts):
    # no pair goes against the claim, but no earlier onset at higher stress is seen either
    for r in runs:
        if r.breakable:
            r.s["crushing"]["onset_displacement_m"] = 0.0


def m_c9_linear(runs):
    find(runs, "unbreakable", 200.0).s["peak"]["tau_Pa"] *= 1.1


def m_c9_order(runs):
    # the strongest breakable group bends more than the weakest
    for s, f in zip(synth.SIGMAS, (1.0, 1.25, 1.25, 1.0)):
        find(runs, "q5.50", s).s["peak"]["tau_Pa"] *= f


def m_c10_contract(runs):
    find(runs, "unbreakable", 150.0).s["height_change"]["final_m"] = 1.5e-3


def m_c10_q0(runs):
    find(runs, "q5.50", 250.0).s["height_change"]["final_m"] = -12e-3


def m_c11_similar(runs):
    find(runs, "q5.50", 300.0).s["height_change"]["final_m"] = -9.5e-3


def m_c11_spread(runs):
    for s in synth.SIGMAS:
        find(runs, "q3.00", s).s["height_change"]["final_m"] = -8e-3 - s * 1e-8


def m_c12_falls(runs):
    sn = find(runs, "q3.75", 200.0).s["snapshots"]
    sn[2]["anisotropy"]["normal"]["xz"]["a"] = 0.35


def m_c12_identical(runs):
    sn = find(runs, "q4.50", 300.0).s["snapshots"]
    sn[0]["anisotropy"]["tangential"]["xz"]["f0_N"] *= 1.2


def m_c12_crushing(runs):
    find(runs, "q3.00", 150.0).s["snapshots"][2]["anisotropy"]["normal"]["xz"]["a"] = 0.29


def m_c13(runs):
    r = find(runs, "q3.00", 250.0)
    r.s["snapshots"][2]["mean_normal_force_N"] = 3 * find(runs, "unbreakable", 250.0).s["snapshots"][2]["mean_normal_force_N"]


def m_c14(runs):
    find(runs, "q5.50", 200.0).s["crush_spatial"]["either"] = 0.3
    find(runs, "q5.50", 150.0).s["crush_spatial"]["either"] = 0.3


MUTATIONS = [
    ("C1", "grows with displacement", m_c1_displacement), ("C1", "grows with axial stress", m_c1_stress),
    ("C2", None, m_c2), ("C3", None, m_c3),
    ("C4", "almost all crushed", m_c4_almost_all), ("C4", "about 20 % crushed twice", m_c4_twice),
    ("C4", "more secondary crushing at higher stress", m_c4_more),
    ("C5", "coincide early", m_c5_early), ("C5", "weaker separate earlier", m_c5_order),
    ("C5", "separate where crushing starts", m_c5_where),
    ("C6", None, m_c6), ("C7", None, m_c7), ("C8", None, m_c8), ("C8", "onset earlier at higher stress", m_c8_tied),
    ("C9", "unbreakable linear", m_c9_linear), ("C9", "more nonlinear for smaller q0", m_c9_order),
    ("C10", "all contract", m_c10_contract), ("C10", "more for smaller q0", m_c10_q0),
    ("C11", "similar at the strongest", m_c11_similar), ("C11", "spread at the weakest", m_c11_spread),
    ("C12", "anisotropy falls during shear", m_c12_falls), ("C12", "identical at 0 %", m_c12_identical),
    ("C12", "lower with more crushing", m_c12_crushing),
    ("C13", None, m_c13), ("C14", None, m_c14),
]


@pytest.mark.parametrize("cid,part,mutate", MUTATIONS, ids=[f"{c}-{p or 'all'}" for c, p, _ in MUTATIONS])
def test_mutation_fails_its_claim(cid, part, mutate):
    runs = world()
    mutate(runs)
    e = verdicts(runs)[cid]
    assert e["verdict"] == "fail", e["reason"]
    if part is not None:
        parts = {p["name"]: p["verdict"] for p in e["parts"]}
        assert parts[part] == "fail", parts


def test_every_claim_has_a_failing_mutation():
    assert {c for c, _, _ in MUTATIONS} == set(IDS)


# ------------------------------------------------------------------------- not evaluable
def test_missing_runs_make_claims_not_evaluable():
    runs = [r for r in world() if r.group == "unbreakable"]
    v = verdicts(runs)
    for cid in ("C1", "C2", "C3", "C4", "C5", "C6", "C7", "C8", "C9", "C11", "C13", "C14"):
        assert v[cid]["verdict"] == "not evaluable", cid
    # evaluated on what there is: the measurable part passes, the comparison across q0 cannot
    parts = {p["name"]: p["verdict"] for p in v["C10"]["parts"]}
    assert parts == {"all contract": "pass", "more for smaller q0": "not evaluable",
                     "more for larger stress": "pass"} and v["C10"]["verdict"] == "not evaluable"


def test_missing_group_and_snapshots():
    runs = [r for r in world() if not (r.group == "q3.00" and r.sigma_kPa == 250.0)]
    assert verdicts(runs)["C4"]["verdict"] == "not evaluable"
    runs = world()
    for r in runs:
        r.s["snapshots"] = []
    v = verdicts(runs)
    assert v["C12"]["verdict"] == v["C13"]["verdict"] == "not evaluable"


def test_c14_too_few_events_not_evaluable():
    runs = world()
    for s in (150.0, 200.0):
        find(runs, "q5.50", s).s["crush_spatial"]["events"] = 5
    e = verdicts(runs)["C14"]
    assert e["verdict"] == "not evaluable" and "10 crush events" in e["reason"]


def test_c4_without_300_is_partly_not_evaluable_but_fails_on_a_measured_part():
    runs = [r for r in world() if not (r.group == "q3.00" and r.sigma_kPa == 300.0)]
    assert verdicts(runs)["C4"]["verdict"] == "not evaluable"
    m_c4_twice(runs)
    assert verdicts(runs)["C4"]["verdict"] == "fail"


def test_c4_second_crushing_not_evaluable_when_children_cannot_crush():
    # a profile whose d_lim is above the children's size (config/profiles/default.yaml)
    runs = world()
    for r in runs:
        r.s["crushing"]["children_can_crush"] = False
    e = verdicts(runs)["C4"]
    parts = {p["name"]: p["verdict"] for p in e["parts"]}
    assert parts == {"almost all crushed": "pass", "about 20 % crushed twice": "not evaluable",
                     "more secondary crushing at higher stress": "not evaluable"}
    assert e["verdict"] == "not evaluable"
    # the part that can be measured still fails the claim when it fails
    m_c4_almost_all(runs)
    assert verdicts(runs)["C4"]["verdict"] == "fail"


# ------------------------------------------------------------------------------ seeds
def test_seed_scatter_reports_spread_and_flip():
    runs = world()
    base = find(runs, "q5.00", 300.0)
    s2, s3 = synth.with_seed(base, 2), synth.with_seed(base, 3)
    s2.s["crushing"]["crushed_fraction"] = 0.05
    s3.s["crushing"]["crushed_fraction"] = 0.2      # C3 fails with this seed
    rep = check(runs + [s2, s3], CFG)
    assert rep["variants"] == ["main", "seed 2", "seed 3"]
    c3 = next(e for e in rep["claims"] if e["id"] == "C3")
    assert c3["verdict"] == "pass"
    sc = c3["seed_scatter"]
    assert sc["verdicts"] == {"main": "pass", "seed 2": "pass", "seed 3": "fail"} and sc["flips"]
    spread = sc["spread"]["uncrushed_fraction/q5.00_s300"]
    assert spread["min"] == pytest.approx(0.8) and spread["max"] == pytest.approx(0.95)
    c2 = next(e for e in rep["claims"] if e["id"] == "C2")
    assert not c2["seed_scatter"]["flips"]


# ---------------------------------------------------------------------- tension, orders
def test_tension_numbers():
    rep = check(world(), CFG)
    t = next(x for x in rep["tension"] if x["group"] == "q5.00" and x["sigma_kPa"] == 250.0)
    k = (3.0 / 5.0) ** 3.3
    assert t["k"] == pytest.approx(k)
    assert t["linear_bound"] == pytest.approx(k * 0.93)
    assert t["jensen_bound"] == pytest.approx(1 - 0.07 ** k)
    assert t["measured"] == pytest.approx(0.93 * 0.08) and t["below_bound"]


def test_runs_whose_servo_lost_the_stress_are_listed_and_their_verdicts_marked():
    runs = world()
    bad = find(runs, "q5.50", 250.0)
    bad.s["servo"] = {"mean_abs_deviation": 0.505}           # the alpha = 0.1 breakable run
    find(runs, "q5.50", 200.0).s["servo"] = {"mean_abs_deviation": 0.014}   # a normal run
    rep = check(runs, CFG)
    assert set(rep["run_checks"]["failed"]) == {bad.name}
    by_id = {e["id"]: e for e in rep["claims"]}
    assert by_id["C3"]["runs_failing_checks"] == [bad.name]  # C3 reads every q5.50 run
    assert all(e["runs_failing_checks"] in ([], [bad.name]) for e in rep["claims"])
    before = verdicts(world())
    assert {k: e["verdict"] for k, e in by_id.items()} == {k: e["verdict"] for k, e in before.items()}
    md = claims.render_md(rep, "synthetic", "abc")
    assert "Runs that failed the run checks" in md and "50.5%" in md and "†" in md


def test_order_violations_pairs_and_tolerances():
    items = [(1, 10.0, "a"), (2, 9.9, "b"), (3, 12.0, "c")]
    assert order_violations(items, True, 0, 0.02) == []          # 1 % dip tolerated
    assert len(order_violations(items, True, 0, 0.0)) == 1
    assert len(order_violations(items, False, 0, 0.0)) == 2      # a→c and b→c rise
    assert order_violations([(1, 1.0, "a"), (2, None, "b")], True) == []   # None = +inf
    assert len(order_violations([(1, 1.0, "a"), (2, None, "b")], False)) == 1
    # a claimed trend must be seen: values tied within the tolerance are a violation
    tied = [(1, 10.0, "a"), (2, 10.1, "b"), (3, 10.0, "c")]
    assert order_violations(tied, True, 0, 0.02)[0].startswith("no trend")
    assert order_violations(tied, False, 0, 0.02)[0].startswith("no trend")
    assert order_violations([(1, None, "a"), (2, None, "b")], True) == []   # nothing comparable


# -------------------------------------------------------------------------------- CLI
def _write_profile(tmp_path, runs, with_claims=True):
    entries = []
    for r in runs:
        p = tmp_path / "summaries" / f"{r.name}.json"
        p.parent.mkdir(exist_ok=True)
        p.write_text(json.dumps(claims.json_safe(r.s)))
        entries.append({"name": r.name, "kind": r.kind, "group": r.group, "q0_MPa": r.q0_MPa,
                        "sigma_kPa": r.sigma_kPa, "seed": r.seed, "result": "x.h5", "summary": str(p)})
    man = {"profile": "synthetic", "commit": "abc", "runs": entries}
    if with_claims:
        man["claims"] = CFG
    mp = tmp_path / "manifest.json"
    mp.write_text(json.dumps(man))
    return mp


def test_cli_writes_json_and_md(tmp_path):
    runs = world()
    m_c3(runs)
    mp = _write_profile(tmp_path, runs)
    assert claims.main(["--manifest", str(mp), "--out-dir", str(tmp_path / "out")]) == 0
    rep = json.loads((tmp_path / "out" / "claims.json").read_text())
    assert rep["counts"] == {"pass": 13, "fail": 1, "not evaluable": 0}
    md = (tmp_path / "out" / "claims.md").read_text()
    assert "| C3: q0 > 4.5 MPa" in md and "**fail**" in md
    assert "C3/C4 tension" in md and "1 − (1 − F_3.0)^k" in md and "| 250 | q5.00 | 93.0% |" in md
    assert not list((tmp_path / "out").glob(".*tmp*"))


def test_cli_falls_back_to_config_file_and_reports_missing_summary(tmp_path, capsys):
    runs = world(groups={"unbreakable": None, "q3.00": 3.0})
    mp = _write_profile(tmp_path, runs, with_claims=False)
    man = json.loads(mp.read_text())
    man["runs"].append({"name": "q5.50_s150", "kind": "main", "group": "q5.50", "q0_MPa": 5.5,
                        "sigma_kPa": 150, "seed": 1, "result": "x", "summary": str(tmp_path / "none.json")})
    mp.write_text(json.dumps(man))
    assert claims.main(["--manifest", str(mp), "--out-dir", str(tmp_path / "o")]) == 0
    rep = json.loads((tmp_path / "o" / "claims.json").read_text())
    assert rep["config"]["C3"]["uncrushed_min"] == 0.9
    assert any("q5.50_s150" in p for p in rep["problems"])
    assert "q5.50_s150" in capsys.readouterr().err


def test_cli_bad_manifest_exit_2(tmp_path, capsys):
    bad = tmp_path / "m.json"
    bad.write_text("{not json")
    assert claims.main(["--manifest", str(bad), "--out-dir", str(tmp_path)]) == 2
    assert str(bad) in capsys.readouterr().err
