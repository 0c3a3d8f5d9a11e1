"""scripts/screenshots.py: headless-chromium screenshots of an HTML page and of a markdown file.

The rendering tests need Debian's chromium (and python3-markdown) and are skipped without
them: `bash scripts/screenshots.sh` installs both, this test never does. The bad-input and
timeout tests need neither.
"""
import importlib.util
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SCRIPT = REPO / "scripts" / "screenshots.py"
_spec = importlib.util.spec_from_file_location("screenshots", SCRIPT)
screenshots = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(screenshots)

needs_chromium = pytest.mark.skipif(screenshots.find_chromium() is None,
                                    reason="chromium not installed (bash scripts/screenshots.sh installs it)")


def png_ok(path, width, height):
    data = Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert data[12:16] == b"IHDR"
    assert screenshots.png_size(path) == (width, height)
    assert data[-8:-4] == b"IEND"                      # written whole
    return data


def no_leftovers(folder):
    return [p.name for p in Path(folder).iterdir() if ".tmp." in p.name]


@needs_chromium
def test_html_to_png(tmp_path):
    page = tmp_path / "page.html"
    page.write_text("<!DOCTYPE html><html><body style='background:#fff'><h1>crushbox</h1>"
                    "<table border=1><tr><th>claim</th><th>verdict</th></tr>"
                    "<tr><td>C1</td><td>pass</td></tr></table></body></html>")
    out = tmp_path / "out" / "page.png"
    assert screenshots.render_html(page, out, 640, 480) == out
    png_ok(out, 640, 480)
    assert no_leftovers(out.parent) == []


@needs_chromium
def test_markdown_to_png(tmp_path):
    pytest.importorskip("markdown", reason="python3-markdown not installed")
    md = tmp_path / "README.md"
    md.write_text("# Title\n\nSome *text*.\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n```bash\necho hi\n```\n")
    page = screenshots.markdown_page(md.read_text(), tmp_path)
    assert "<table>" in page and "<pre><code" in page and "<em>text</em>" in page
    assert f'<base href="{tmp_path.resolve().as_uri()}/">' in page
    out = tmp_path / "readme.png"
    screenshots.render_markdown(md, out, 800, 600)
    png_ok(out, 800, 600)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["README.md", "readme.png"]


def test_missing_profile_pages_exit_2_and_write_nothing(tmp_path):
    (tmp_path / "README.md").write_text("# x\n")
    (tmp_path / "results" / "other").mkdir(parents=True)
    before = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*"))
    r = subprocess.run([sys.executable, str(SCRIPT), "nosuch", "--root", str(tmp_path)],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2, r.stderr
    assert "results/nosuch/index.html" in r.stderr and "results/nosuch-fromdata/index.html" in r.stderr
    assert sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*")) == before
    assert screenshots.main(["../x", "--root", str(tmp_path)]) == 2


def test_fromdata_fallback_is_found_and_said(tmp_path):
    (tmp_path / "results" / "p-fromdata").mkdir(parents=True)
    (tmp_path / "results" / "p-fromdata" / "index.html").write_text("<p>x</p>")
    page, note = screenshots.index_page(tmp_path, "p")
    assert page == tmp_path / "results" / "p-fromdata" / "index.html"
    assert "results/p/index.html does not exist" in note
    (tmp_path / "results" / "p").mkdir()
    (tmp_path / "results" / "p" / "index.html").write_text("<p>y</p>")
    assert screenshots.index_page(tmp_path, "p") == (tmp_path / "results" / "p" / "index.html", None)


def test_hanging_or_failing_chromium_is_an_error_and_leaves_nothing(tmp_path):
    fake = tmp_path / "chromium"
    fake.write_text("#!/bin/sh\nsleep 30 &\nwait\n")          # a browser with a child, never done
    fake.chmod(0o755)
    out = tmp_path / "docs" / "x.png"
    t0 = time.monotonic()
    with pytest.raises(screenshots.ScreenshotError, match="within 1 s"):
        screenshots.screenshot("file:///nothing.html", out, 640, 480, chromium=str(fake), timeout=1)
    assert time.monotonic() - t0 < 10
    assert list(out.parent.iterdir()) == []
    fake.write_text("#!/bin/sh\necho broken >&2\nexit 3\n")
    with pytest.raises(screenshots.ScreenshotError, match="status 3(.|\n)*broken"):
        screenshots.screenshot("file:///nothing.html", out, 640, 480, chromium=str(fake))
    fake.write_text("#!/bin/sh\nfor a; do case $a in --screenshot=*) printf 'not png' > \"${a#*=}\";; esac; done\n")
    with pytest.raises(screenshots.ScreenshotError, match="not a PNG"):
        screenshots.screenshot("file:///nothing.html", out, 640, 480, chromium=str(fake))
    assert list(out.parent.iterdir()) == []
    # main: the same as exit status 1 with a message
    (tmp_path / "README.md").write_text("# x\n")
    (tmp_path / "results" / "p").mkdir(parents=True)
    (tmp_path / "results" / "p" / "index.html").write_text("<p>x</p>")
    assert screenshots.main(["p", "--root", str(tmp_path), "--chromium", str(fake)]) == 1
    assert list(out.parent.iterdir()) == []
