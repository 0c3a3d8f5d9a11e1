"""workflow/scripts/trust_table.py: the README's trust table from claims.json (14 rows, the
deciding comparison's margin in standard errors, the departures that could flip each claim),
its --check of a README's table between the markers, and bad input."""
import copy
import json
from pathlib import Path

import trust_table

REPO = Path(__file__).resolve().parents[2]
SMOKE = REPO / "data" / "reference" / "smoke" / "claims.json"


def rows(text: str) -> list[list[str]]:
    """The table's data rows, split into cells."""
    out = [ln for ln in text.splitlines() if ln.startswith("| C")]
    return [[c.strip() for c in ln.strip("|").split("|")] for ln in out]


def comparison(mean, se, verdict, *, margin=0.0, band=None, method="t-test", p_pass=1.0, p_fail=1.0,
               only_fails=False, values=None, censored=None, fail_level=None, gated=None, sd_source="seed scatter",
               sides=None):
    return {"label": "x", "quantity": "q", "mean": mean, "se": se, "margin": margin, "band": band,
            "method": method, "p_pass": p_pass, "p_fail": p_fail, "only_fails": only_fails,
            "values": values or {"1": mean, "2": mean, "3": mean}, "censored": censored or {},
            "fail_level": fail_level, "gated": gated or {}, "verdict": verdict, "sd_source": sd_source,
            "sides": sides or {}}


def claim(cid, verdict, *comps, ungated=None):
    return {"id": cid, "verdict": verdict, "ungated": ungated, "claim": f"claim {cid}", "ours": f"ours {cid}",
            "paper": f"paper {cid}", "parts": [{"name": "p", "verdict": verdict, "comparisons": list(comps)}]}


def handmade() -> dict:
    """Fourteen claims with known numbers, one case of the margin's definition each."""
    C = [
        # pass: the weakest statement is the one with the larger p_pass: (0.3 − 0)/0.1
        claim("C1", "pass", comparison(0.5, 0.1, "pass", margin=0.1, p_pass=0.001),
              comparison(0.3, 0.1, "pass", p_pass=0.02)),
        # fail: the failing comparison with the smaller p_fail: (−0.5 + 0.1)/0.1
        claim("C2", "fail", comparison(-0.5, 0.1, "fail", margin=0.1, p_fail=0.0005),
              comparison(-0.3, 0.1, "fail", p_fail=0.01), comparison(0.4, 0.1, "pass", p_pass=0.001)),
        # a band: min(0.2 − 0.1 − 0.01, 0.3 − 0.01 − 0.2)/0.02
        claim("C3", "pass", comparison(0.2, 0.02, "pass", margin=0.01, band=[0.1, 0.3], p_pass=0.001)),
        # a sign test: seeds 1 (censored at most −1) and 2 below −margin, seed 3 above
        claim("C4", "fail", comparison(-0.8, None, "fail", method="sign test", p_fail=0.01,
                                       values={"1": -1.0, "2": -2.0, "3": 0.5}, censored={"1": -1},
                                       sides={"1": -1, "2": -1, "3": 1})),
        claim("C5", "pass", comparison(0.2, 0.0, "pass", method="exact", p_pass=0.0)),
        # inconclusive: the second is closer to deciding (p_fail/level 0.8 < p_pass/α 4): (−0.25 + 0.05)/0.1
        claim("C6", "inconclusive", comparison(0.2, 0.1, "inconclusive", p_pass=0.1, p_fail=0.9, fail_level=0.0125),
              comparison(-0.25, 0.1, "inconclusive", margin=0.05, p_pass=0.5, p_fail=0.02, fail_level=0.025)),
        claim("C7", "not evaluable", comparison(0.1, 0.1, "not evaluable", gated={"r": "servo"}), ungated="pass"),
        # a reversal check (only_fails) never decides a pass: the statement does, 0.6/0.2
        claim("C8", "pass", comparison(0.6, 0.2, "pass", p_pass=0.01),
              comparison(0.01, 0.1, "inconclusive", only_fails=True, p_pass=0.4, p_fail=0.3)),
        # a failed reversal check decides the fail: (−0.9 + 0)/0.3
        claim("C9", "fail", comparison(0.6, 0.2, "pass", p_pass=0.01),
              comparison(-0.9, 0.3, "fail", only_fails=True, p_fail=0.002)),
        # a gated comparison stays out: the ungated inconclusive one decides, (0.15 − 0)/0.1 to pass
        claim("C10", "inconclusive", comparison(-5.0, 0.1, "not evaluable", p_fail=1e-9, gated={"r": "onset"}),
              comparison(0.15, 0.1, "inconclusive", p_pass=0.08, p_fail=0.95, fail_level=0.025)),
        # a bounded t-test on its t-test side: (0.7 − 0.1)/0.2
        claim("C11", "pass", comparison(0.7, 0.2, "pass", margin=0.1, method="bounded t-test", p_pass=0.01,
                                        censored={"1": 1}, sd_source="t-test on bounds for the pass side, sign test")),
        claim("C12", "pass", comparison(0.5, 0.2, "pass", method="fallback", p_pass=0.006, values={"1": 0.5})),
        claim("C13", "inconclusive", comparison(0.5, None, "inconclusive", method="none", values={"1": 0.5})),
        claim("C14", "pass", comparison(1.0, 0.25, "pass", margin=0.5, p_pass=0.03)),
    ]
    return {"profile": "handmade", "commit": "0123456789abcdef", "ensemble": {"alpha": 0.025},
            "counts": {"pass": 7, "fail": 3, "inconclusive": 3, "not evaluable": 1}, "claims": C}


def write(tmp_path, report, name="claims.json") -> Path:
    p = tmp_path / name
    p.write_text(json.dumps(report))
    return p


def test_smoke_claims_give_fourteen_rows(tmp_path, capsys):
    out = tmp_path / "t.md"
    assert trust_table.main(["--claims", str(SMOKE), "--out", str(out)]) == 0
    r = rows(out.read_text())
    assert [c[0].split(":")[0] for c in r] == [f"C{i}" for i in range(1, 15)]
    assert all(len(c) == 6 for c in r)
    # the smoke profile's one seed gates every claim: no margin, the verdict says why
    assert all(c[4] == "–" and c[1].startswith("**not evaluable**") for c in r)
    # every claim rests on the seeds, and nothing has been judged yet
    assert all("seeds per group" in c[5] and "not yet judged" in c[5] for c in r)
    by = {c[0].split(":")[0]: c for c in r}
    assert "stiffness × 0.1" in by["C1"][5] and "d_lim 3.2 mm" in by["C4"][5] and "damping" in by["C12"][5]
    assert "rate 200 mm/s" in by["C6"][5] and "growth 4.5 ms" in by["C9"][5]
    assert "stiffness" not in by["C10"][5]
    # stdout gives the same table
    assert trust_table.main(["--claims", str(SMOKE)]) == 0
    assert capsys.readouterr().out == out.read_text()


def test_margin_column_on_known_numbers(tmp_path):
    out = tmp_path / "t.md"
    assert trust_table.main(["--claims", str(write(tmp_path, handmade())), "--out", str(out)]) == 0
    margin = {c[0].split(":")[0]: c[4] for c in rows(out.read_text())}
    assert margin == {
        "C1": "+3.0", "C2": "−4.0", "C3": "+4.5", "C4": "2/3 seeds (sign test)", "C5": "exact",
        "C6": "−2.0 (to fail)", "C7": "–", "C8": "+3.0", "C9": "−3.0", "C10": "+1.5 (to pass)",
        "C11": "+3.0", "C12": "+2.5 (configured sd)", "C13": "one seed, no scatter (to pass)", "C14": "+2.0"}
    verdicts = {c[0].split(":")[0]: c[1] for c in rows(out.read_text())}
    assert verdicts["C7"] == "**not evaluable** (run checks; without them pass)"


def test_bad_input_exits_2(tmp_path, capsys):
    good = handmade()
    assert trust_table.main(["--claims", str(tmp_path / "missing.json")]) == 2
    broken = tmp_path / "broken.json"
    broken.write_text("{not json")
    assert trust_table.main(["--claims", str(broken)]) == 2
    short = copy.deepcopy(good)
    short["claims"] = short["claims"][:13]
    assert trust_table.main(["--claims", str(write(tmp_path, short, "short.json"))]) == 2
    twice = copy.deepcopy(good)
    twice["claims"][1]["id"] = "C1"
    assert trust_table.main(["--claims", str(write(tmp_path, twice, "twice.json"))]) == 2
    odd = copy.deepcopy(good)
    odd["claims"][0]["verdict"] = "maybe"
    assert trust_table.main(["--claims", str(write(tmp_path, odd, "odd.json"))]) == 2
    deps = tmp_path / "departures.yaml"
    deps.write_text("departures:\n  - {name: x, claims: [C15]}\n")
    assert trust_table.main(["--claims", str(write(tmp_path, good)), "--departures", str(deps)]) == 2
    err = capsys.readouterr().err
    assert "missing.json" in err and "broken.json" in err and "departures.yaml" in err and "C15" in err


def readme(tmp_path, table: str) -> Path:
    p = tmp_path / "README.md"
    p.write_text(f"# x\n\nintro\n\n{trust_table.BEGIN}\n{table}{trust_table.END}\n\n## more\n")
    return p


def test_check_detects_a_stale_table(tmp_path, capsys):
    claims = write(tmp_path, handmade())
    table = trust_table.render(trust_table.load_claims(str(claims)), trust_table.load_departures(trust_table.DEPARTURES))
    fresh = readme(tmp_path, table)
    assert trust_table.main(["--claims", str(claims), "--check", str(fresh)]) == 0
    # one verdict changed in claims.json: the README's table is stale
    changed = handmade()
    changed["claims"][13]["parts"][0]["comparisons"][0]["mean"] = 1.5
    claims2 = write(tmp_path, changed, "claims2.json")
    assert trust_table.main(["--claims", str(claims2), "--check", str(fresh)]) == 1
    assert "stale" in capsys.readouterr().err
    # a hand edit of the README's table is stale too
    edited = readme(tmp_path, table.replace("+4.5", "+9.9"))
    assert trust_table.main(["--claims", str(claims), "--check", str(edited)]) == 1
    # --update rewrites only the text between the markers, and the check then passes
    assert trust_table.main(["--claims", str(claims2), "--update", str(edited)]) == 0
    text = edited.read_text()
    assert text.startswith("# x\n\nintro\n\n") and text.endswith(f"{trust_table.END}\n\n## more\n")
    assert trust_table.main(["--claims", str(claims2), "--check", str(edited)]) == 0
    # no markers: bad input
    bare = tmp_path / "bare.md"
    bare.write_text("# no table here\n")
    assert trust_table.main(["--claims", str(claims), "--check", str(bare)]) == 2


def test_departures_file_names_every_claim_it_lists():
    deps = trust_table.load_departures(trust_table.DEPARTURES)
    names = [d["name"] for d in deps]
    assert names[:6] == ["stiffness × 0.1", "damping", "d_lim 3.2 mm", "growth 4.5 ms", "rate 200 mm/s",
                         "seeds per group"]
    assert all(d.get("why") for d in deps)
    seeds = next(d for d in deps if d["name"] == "seeds per group")
    assert seeds["claims"] == trust_table.IDS


def test_short_words_for_every_claim():
    assert sorted(trust_table.SHORT, key=lambda c: int(c[1:])) == trust_table.IDS
