"""The workflow's own scripts: run-config writer, parameters table, index page."""
import json
import os
from pathlib import Path

import yaml

import make_index
import make_parameters
import make_run_config

REPO = Path(__file__).resolve().parents[2]


def test_run_config_round_trip(tmp_path):
    cfg = {"seed": 2, "axial_stress_kPa": 150, "consolidation": {"ufr_target": 1e-5},
           "crushing": {"unbreakable": False, "q0_MPa": 3.0}, "output": {"snapshots_mm": [0, 8.8, 17.6]}}
    out = tmp_path / "run.yaml"
    assert make_run_config.main(["--json", json.dumps(cfg), "--header", "x", "-o", str(out)]) == 0
    assert yaml.safe_load(out.read_text()) == cfg
    assert out.read_text().startswith("# x\n")


def test_docs_key_tables():
    docs = make_parameters.parse_docs(str(REPO / "docs" / "shear.md"))
    assert docs["box.width_mm"]["unit"] == "mm"
    assert docs["box.width_mm"]["source"].startswith("[paper]")
    assert docs["axial_stress_kPa"]["unit"] == "kPa"          # top-level table
    assert "contact.kn_N_m" in docs and "contact.ks_N_m" in docs   # two keys in one row
    assert make_parameters.source_tag(docs["dynamics.local_damping"]["source"]) == "SPEC"


def test_flatten():
    assert make_parameters.flatten({"a": {"b": 1, "c": {"d": [1, 2]}}, "e": {}}) == \
        {"a.b": 1, "a.c.d": [1, 2], "e": {}}


def test_markdown_renders_tables_and_escapes():
    md = "# T\n\nSome *text* with `a<b` & **bold**.\n\n| a | b |\n|---|---|\n| 1 \\| 2 | pass |\n\n- x\n- y\n"
    h = make_index.markdown(md, verdict_classes=True)
    assert "<h3>T</h3>" in h
    assert "<em>text</em>" in h and "<code>a&lt;b</code>" in h and "&amp;" in h and "<strong>bold</strong>" in h
    assert '<tr class="pass"><td>1 | 2</td><td>pass</td></tr>' in h
    assert "<ul><li>x</li><li>y</li></ul>" in h
    assert "<script" not in make_index.markdown("<script>alert(1)</script>")


def test_index_page(tmp_path):
    fig = tmp_path / "figures"
    fig.mkdir()
    (fig / "fig04_psd.png").write_bytes(b"\x89PNG")
    (fig / "fig04_psd.caption.md").write_text("Caption **one**.\n")
    man = {"profile": "p", "commit": "abc", "description": "d", "seeds": [1, 2],
           "runs": [{"name": "unbreakable_s150", "kind": "main", "sigma_kPa": 150, "seed": 1,
                     "shear_velocity_mm_s": 50.0, "inertial_number": 6e-4,
                     "result": "r.h5", "summary": "s.json"}]}
    (tmp_path / "manifest.json").write_text(json.dumps(man))
    (tmp_path / "claims.md").write_text("| claim | verdict |\n|---|---|\n| C1 | **fail** |\n")
    (tmp_path / "claims.json").write_text(json.dumps({"claims": [{"id": "C1", "verdict": "fail"}]}))
    out = tmp_path / "index.html"
    assert make_index.main(["--manifest", str(tmp_path / "manifest.json"), "--figures-dir", str(fig),
                            "--figures", "fig04_psd", "fig05_validation",
                            "--claims-json", str(tmp_path / "claims.json"), "--claims-md", str(tmp_path / "claims.md"),
                            "-o", str(out)]) == 0
    h = out.read_text()
    assert 'src="figures/fig04_psd.png"' in h and "Caption <strong>one</strong>." in h
    assert "fig05_validation.png is missing" in h
    assert "<code>abc</code>" in h and "profile" in h and ">1, 2<" in h
    assert '<tr class="fail">' in h and "fail 1" in h
    assert "http" not in h.replace('lang="en"', "")        # nothing from the network


def test_index_counts_one_verdict_per_claim_not_its_parts(tmp_path):
    p = tmp_path / "claims.json"
    p.write_text(json.dumps({"claims": [
        {"id": "C1", "verdict": "fail", "parts": [{"verdict": "pass"}, {"verdict": "fail"}]},
        {"id": "C2", "verdict": "pass", "parts": [{"verdict": "pass"}]},
        {"id": "C3", "verdict": "not evaluable", "parts": []}]}))
    assert make_index.verdict_counts(str(p)) == {"fail": 1, "pass": 1, "not evaluable": 1}
    assert make_index.verdict_counts(str(tmp_path / "missing.json")) == {}


def test_index_verdict_grid_one_row_per_claim_with_thumbnails(tmp_path):
    fig = tmp_path / "figures"
    fig.mkdir()
    (fig / "fig09_size_classes.png").write_bytes(b"\x89PNG")
    p = tmp_path / "claims.json"
    p.write_text(json.dumps({"protocol": {"shear_velocity_mm_s": [1000, 1000], "stiffness_scale": [1, 1],
                                          "inertial_number_median": [0.01, 0.02], "seeds": [1, 2],
                                          "growth_duration_s": [0.003, 0.003], "local_damping": [0.3, 0.3]},
                             "claims": [
        {"id": "C3", "claim": "q0 > 4.5 MPa", "verdict": "inconclusive", "label": "inconclusive",
         "ours": "uncrushed 97.0%", "paper": "> 90 % uncrushed", "seeds_agree": [2, 2],
         "figures": ["fig09_size_classes"]},
        {"id": "C6", "claim": "peak", "verdict": "not evaluable", "label": "not evaluable: run checks",
         "ours": "", "paper": "lower", "seeds_agree": [1, 2], "seeds_agree_trends": [2, 2],
         "agree_label": "1/2 (every step), 2/2 (trends)", "figures": ["fig10_shear_stress"]}]}))
    rel = lambda x: os.path.relpath(x, tmp_path)
    h = make_index.verdict_grid(str(p), str(fig), rel)
    assert h.count("<tr class=") == 2
    assert '<tr class="inc">' in h and "uncrushed 97.0%" in h and "&gt; 90 % uncrushed" in h and "2/2" in h
    assert '<img src="figures/fig09_size_classes.png"' in h and 'href="#fig10_shear_stress"' in h
    assert "not evaluable: run checks" in h and '<tr class="ne">' in h
    assert "<td>1/2 (every step), 2/2 (trends)</td>" in h
    # the index shows the claims checker's own sentence (one renderer: report.protocol_text)
    d = json.loads(p.read_text())
    assert make_index.protocol_line(str(p)) == ""            # a claims.json without it: nothing
    d["protocol_text"] = "shear velocity 1000 mm/s, growth <3> ms; seeds 1, 2"
    p.write_text(json.dumps(d))
    assert make_index.protocol_line(str(p)) == \
        '<p class="proto"><b>Protocol:</b> shear velocity 1000 mm/s, growth &lt;3&gt; ms; seeds 1, 2.</p>'
