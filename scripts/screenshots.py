#!/usr/bin/python3
"""The screenshots a reviewer sees, taken with Debian's headless chromium.

    bash scripts/screenshots.sh [PROFILE]        (installs chromium and python3-markdown, then this)
    /usr/bin/python3 scripts/screenshots.py [PROFILE] [--index-size WxH] [--readme-size WxH]

writes
    docs/index_<PROFILE>.png        results/<PROFILE>/index.html (else results/<PROFILE>-fromdata/
                                    index.html, which `bash scripts/run.sh fromdata PROFILE` makes)
    docs/readme_first_screen.png    README.md rendered with python3-markdown, its first screen

Exit status: 0 written; 1 chromium failed, timed out or is missing, or this script was
stopped by a signal (nothing half-written is left: each PNG is written under a temporary
name, checked and renamed into place); 2 bad input (no index page for the profile, no
README.md), nothing written. docs/workflow.md, "Screenshots".
"""
import argparse
import html
import os
import re
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

# 1400 px wide, as docs/index_default.png; 3700 px tall shows the page's head, the protocol
# line, the whole claims table and the first figure with its caption (smoke and default pages).
INDEX_SIZE = (1400, 3700)
README_SIZE = (1280, 900)
TIMEOUT_S = 120

# As root, headless, offline: no sandbox (root), no GPU, and nothing that reaches for the
# network on its own (QUIC, background networking, component updates, sync), so that chromium
# neither waits on the closed network nor writes outside its fresh --user-data-dir.
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--hide-scrollbars", "--force-device-scale-factor=1"]

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"

# Close to GitHub's rendering of a README: its font stack, 16 px text, 980 px column, headings
# with a rule, grey code blocks, a table with borders and striped rows.
README_CSS = """
body{margin:0;background:#fff}
.markdown-body{box-sizing:border-box;max-width:980px;margin:0 auto;padding:32px 45px;color:#1f2328;
 font-family:-apple-system,BlinkMacSystemFont,"Segoe UI","Noto Sans",Helvetica,Arial,sans-serif;
 font-size:16px;line-height:1.5;word-wrap:break-word}
.markdown-body h1,.markdown-body h2{padding-bottom:.3em;border-bottom:1px solid #d1d9e0}
.markdown-body h1{font-size:2em;margin:0 0 16px}.markdown-body h2{font-size:1.5em;margin:24px 0 16px}
.markdown-body h3{font-size:1.25em;margin:24px 0 16px}
.markdown-body h1,.markdown-body h2,.markdown-body h3,.markdown-body h4{font-weight:600;line-height:1.25}
.markdown-body p,.markdown-body ul,.markdown-body ol,.markdown-body pre,.markdown-body table{margin:0 0 16px}
.markdown-body ul,.markdown-body ol{padding-left:2em}.markdown-body li+li{margin-top:.25em}
.markdown-body a{color:#0969da;text-decoration:none}
.markdown-body code{font-family:ui-monospace,SFMono-Regular,Menlo,Consolas,"DejaVu Sans Mono",monospace;
 font-size:85%;padding:.2em .4em;background:rgba(129,139,152,.12);border-radius:6px}
.markdown-body pre{padding:16px;overflow:auto;background:#f6f8fa;border-radius:6px;line-height:1.45}
.markdown-body pre code{padding:0;background:none;font-size:85%;white-space:pre}
.markdown-body table{border-collapse:collapse;display:block;width:max-content;max-width:100%;overflow:auto}
.markdown-body th,.markdown-body td{padding:6px 13px;border:1px solid #d1d9e0}
.markdown-body th{font-weight:600}.markdown-body tr:nth-child(2n){background:#f6f8fa}
.markdown-body img{max-width:100%;box-sizing:content-box}
.markdown-body blockquote{margin:0 0 16px;padding:0 1em;color:#59636e;border-left:.25em solid #d1d9e0}
"""


class ScreenshotError(Exception):
    """Chromium failed, timed out or wrote no valid PNG: exit status 1."""


class InputError(Exception):
    """Nothing to render: exit status 2."""


class Stopped(BaseException):
    """This script received SIGTERM or SIGHUP (SIGINT raises KeyboardInterrupt)."""

    def __init__(self, signum):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def png_size(path):
    """(width, height) from the PNG's IHDR chunk; ScreenshotError unless it is a PNG."""
    try:
        with open(path, "rb") as f:
            head = f.read(24)
    except OSError as e:
        raise ScreenshotError(f"{path}: {e.strerror}") from None
    if len(head) < 24 or head[:8] != PNG_MAGIC or head[12:16] != b"IHDR":
        raise ScreenshotError(f"{path}: not a PNG file ({len(head)} bytes read)")
    return struct.unpack(">II", head[16:24])


def find_chromium():
    return shutil.which("chromium") or ("/usr/bin/chromium" if os.access("/usr/bin/chromium", os.X_OK) else None)


def _kill_group(proc):
    """SIGKILL chromium's process group (its browser, zygote, renderer and GPU processes)."""
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def screenshot(url, out, width, height, chromium=None, timeout=TIMEOUT_S):
    """Chromium's screenshot of `url` in a width x height window, as the PNG `out`.

    Written under a temporary name beside `out`, checked (PNG, size as asked) and renamed into
    place, so `out` is either the old file or the whole new one. A fresh empty profile
    (--user-data-dir) per call, removed after. Raises ScreenshotError on a timeout, a non-zero
    exit, death by a signal or a missing/wrong PNG.
    """
    chromium = chromium or find_chromium()
    if not chromium:
        raise ScreenshotError("chromium is not installed: bash scripts/screenshots.sh installs it "
                              "(Debian's package chromium)")
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix="crushbox-chromium-"))
    fd, tmp = tempfile.mkstemp(prefix=f".{out.stem}.", suffix=".tmp.png", dir=out.parent)
    os.close(fd)
    os.unlink(tmp)                       # chromium creates it: its existence says it wrote
    tmp = Path(tmp)
    (work / "profile").mkdir()
    cmd = [chromium, *CHROMIUM_FLAGS, f"--user-data-dir={work / 'profile'}",
           f"--window-size={width},{height}", f"--screenshot={tmp}", url]
    log_path = work / "chromium.log"
    proc = None
    try:
        with open(log_path, "wb") as log:
            proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                                    start_new_session=True)
        try:
            rc = proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            _kill_group(proc)
            proc.wait()
            raise ScreenshotError(f"chromium did not finish {url} within {timeout:g} s: stopped"
                                  f"{_log_tail(log_path)}") from None
        if rc < 0:
            raise ScreenshotError(f"chromium was ended by {signal.Signals(-rc).name} on {url}"
                                  f"{_log_tail(log_path)}")
        if rc != 0:
            raise ScreenshotError(f"chromium exited with status {rc} on {url}{_log_tail(log_path)}")
        if not tmp.exists():
            raise ScreenshotError(f"chromium wrote no screenshot of {url}{_log_tail(log_path)}")
        size = png_size(tmp)
        if size != (width, height):
            raise ScreenshotError(f"chromium's screenshot of {url} is {size[0]}x{size[1]}, "
                                  f"not the {width}x{height} asked for")
        os.replace(tmp, out)
    finally:
        if proc is not None:
            if proc.poll() is None:
                _kill_group(proc)
                proc.wait()
            _kill_group(proc)            # anything of its group still left
        tmp.unlink(missing_ok=True)
        shutil.rmtree(work, ignore_errors=True)
    return out


def _log_tail(path, lines=8):
    """Chromium's last lines that are not its harmless complaints about the missing D-Bus."""
    try:
        text = path.read_text(errors="replace").splitlines()
    except OSError:
        return ""
    text = [t for t in text if "dbus" not in t.lower() and "unexpected operator" not in t]
    return "".join(f"\n  chromium: {t}" for t in text[-lines:])


def markdown_page(md_text, base_dir, title="README"):
    """A whole HTML page of the markdown (tables, fenced code), relative links under base_dir."""
    import markdown              # Debian's python3-markdown
    body = markdown.markdown(md_text, extensions=["tables", "fenced_code"], output_format="html")
    base = Path(base_dir).resolve().as_uri() + "/"
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
            f"<base href=\"{html.escape(base)}\">\n<title>{html.escape(title)}</title>\n"
            f"<style>{README_CSS}</style></head>\n<body><article class=\"markdown-body\">\n{body}\n"
            "</article></body></html>\n")


def render_html(html_path, out, width, height, **kw):
    """Screenshot of an HTML file on disk (its relative links resolve beside it)."""
    return screenshot(Path(html_path).resolve().as_uri(), out, width, height, **kw)


def render_markdown(md_path, out, width, height, base_dir=None, **kw):
    """Screenshot of a markdown file rendered as GitHub would, roughly; images are resolved
    relative to base_dir (default: the file's folder). The HTML goes to a temporary folder."""
    md_path = Path(md_path)
    page = markdown_page(md_path.read_text(encoding="utf-8"), base_dir or md_path.parent, md_path.name)
    work = Path(tempfile.mkdtemp(prefix="crushbox-markdown-"))
    try:
        page_path = work / (md_path.stem + ".html")
        page_path.write_text(page, encoding="utf-8")
        return render_html(page_path, out, width, height, **kw)
    finally:
        shutil.rmtree(work, ignore_errors=True)


def index_page(root, profile):
    """(path, note) of the profile's index page: results/P/, else results/P-fromdata/."""
    results = Path(root) / "results"
    page = results / profile / "index.html"
    if page.is_file():
        return page, None
    fallback = results / f"{profile}-fromdata" / "index.html"
    if fallback.is_file():
        return fallback, (f"results/{profile}/index.html does not exist: using "
                          f"results/{profile}-fromdata/index.html (bash scripts/run.sh fromdata {profile})")
    raise InputError(f"no index page for profile {profile!r}: neither results/{profile}/index.html nor "
                     f"results/{profile}-fromdata/index.html exists under {Path(root).resolve()}; make one "
                     f"with the workflow (docs/workflow.md) or `bash scripts/run.sh fromdata {profile}` "
                     f"(docs/reference_data.md)")


def _size(text):
    m = re.fullmatch(r"(\d+)[x,](\d+)", text)
    if not m or not (100 <= int(m[1]) <= 10000 and 100 <= int(m[2]) <= 20000):
        raise argparse.ArgumentTypeError(f"{text!r}: give WIDTHxHEIGHT in pixels, e.g. 1400x3700")
    return int(m[1]), int(m[2])


def _on_signal(signum, frame):
    raise Stopped(signum)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("profile", nargs="?", default="default", help="results/<PROFILE>/ (default: default)")
    ap.add_argument("--index-size", type=_size, default=INDEX_SIZE, metavar="WxH",
                    help="window of the index page (default %(default)s)")
    ap.add_argument("--readme-size", type=_size, default=README_SIZE, metavar="WxH",
                    help="window of README's first screen (default %(default)s)")
    ap.add_argument("--timeout", type=float, default=TIMEOUT_S, help="seconds per chromium call")
    ap.add_argument("--root", default=str(REPO), help="repository root: results/, README.md, docs/ under it")
    ap.add_argument("--chromium", default=None, help="chromium binary (default: chromium on PATH)")
    args = ap.parse_args(argv)

    old = {s: signal.signal(s, _on_signal) for s in (signal.SIGTERM, signal.SIGHUP)}
    try:
        root = Path(args.root)
        if not re.fullmatch(r"[A-Za-z0-9_][A-Za-z0-9_.-]*", args.profile):
            raise InputError(f"{args.profile!r} is not a profile name")
        page, note = index_page(root, args.profile)
        readme = root / "README.md"
        if not readme.is_file():
            raise InputError(f"{readme} does not exist")
        if note:
            print(f"screenshots: {note}", flush=True)
        kw = {"chromium": args.chromium, "timeout": args.timeout}
        jobs = [("index", lambda out: render_html(page, out, *args.index_size, **kw),
                 root / "docs" / f"index_{args.profile}.png", page, args.index_size),
                ("README", lambda out: render_markdown(readme, out, *args.readme_size, base_dir=root, **kw),
                 root / "docs" / "readme_first_screen.png", readme, args.readme_size)]
        for _, render, out, src, (w, h) in jobs:
            render(out)
            print(f"screenshots: {_rel(src, root)} -> {_rel(out, root)} ({w}x{h})", flush=True)
        return 0
    except InputError as e:
        print(f"screenshots: error: {e}", file=sys.stderr)
        return 2
    except ScreenshotError as e:
        print(f"screenshots: error: {e}", file=sys.stderr)
        return 1
    except (Stopped, KeyboardInterrupt) as e:
        name = e.args[0] if isinstance(e, Stopped) else "SIGINT"
        print(f"screenshots: stopped by {name}; chromium ended, no partial PNG left", file=sys.stderr)
        return 1
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def _rel(path, root):
    try:
        return str(Path(path).resolve().relative_to(Path(root).resolve()))
    except ValueError:
        return str(path)


if __name__ == "__main__":
    sys.exit(main())
