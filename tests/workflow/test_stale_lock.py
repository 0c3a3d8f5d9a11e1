"""A Snakemake run killed outright leaves its lock behind; the same command, run again through
workflow/scripts/snakemake_lock.py (as scripts/run.sh runs it), removes that stale lock and
finishes with the results of an uninterrupted run. A lock held by a live Snakemake is
reported and left alone. The runs work in temporary directories that link the repository's
sources, so results/ and .snakemake/ of the checkout are not touched."""
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import snakemake_lock

REPO = Path(__file__).resolve().parents[2]
BUILD = REPO / os.environ.get("CRUSHBOX_BUILD", "build")
ENGINE = BUILD / "engine" / "crushbox"
SNAKEMAKE = shutil.which("snakemake")
HELPER = REPO / "workflow" / "scripts" / "snakemake_lock.py"
# One specimen and one breakable shear of the smoke profile: two engine jobs, the least that
# has a finished job and a killed one. A checkpoint at every forced rebuild (2000 steps here,
# not every 10 min) lets the killed shear resume from one.
RUN = "q3.00_s150"
TARGET = f"results/smoke/runs/{RUN}.h5"
OVERLAY = "main: {run: {run: {checkpoint_interval_s: 0}}}\n"


def workdir(path: Path) -> Path:
    """A working directory with the repository's sources linked in and nothing of its own."""
    path.mkdir()
    for name in ("workflow", "config", "analysis", "figures", "docs"):
        (path / name).symlink_to(REPO / name)
    (path / "overlay.yaml").write_text(OVERLAY)
    return path


def command() -> list[str]:
    """scripts/run.sh's Snakemake command line, on one core."""
    return [sys.executable, str(HELPER), SNAKEMAKE, "--cores", "1", "--rerun-incomplete", "--keep-going",
            "--configfile", "config/profiles/smoke.yaml", "overlay.yaml", "--config", f"build_dir={BUILD}",
            "--", TARGET]


def env():
    return dict(os.environ, USER=os.environ.get("USER", "root"), OMP_WAIT_POLICY="PASSIVE")


def run(cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(command(), cwd=cwd, env=env(), capture_output=True, text=True, timeout=900)


def h5_content(path: Path) -> dict:
    """Every dataset's and attribute's value but the provenance's (wall-clock times, command line)."""
    import h5py
    out = {}

    def visit(name, obj):
        if name.split("/")[0] == "provenance":
            return
        for k, v in obj.attrs.items():
            out[f"{name}@{k}"] = repr(v)
        if isinstance(obj, h5py.Dataset):
            out[name] = obj[()].tobytes() if obj.shape else repr(obj[()])

    with h5py.File(path, "r") as f:
        for k, v in f.attrs.items():
            out[f"@{k}"] = repr(v)
        f.visititems(visit)
    return out


def engine_commands(cwd: Path) -> list[str]:
    """The subcommands (prepare, shear) of the engine runs working in cwd."""
    out = []
    for pid, what in snakemake_lock.live_processes(os.path.realpath(cwd)):
        try:
            argv = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if what == "engine run" and len(argv) > 1:
            out.append(argv[1].decode())
    return out


@pytest.mark.skipif(SNAKEMAKE is None, reason="snakemake is not installed")
@pytest.mark.skipif(not os.access(ENGINE, os.X_OK), reason="engine not built")
def test_a_killed_run_reruns_to_the_uninterrupted_results(tmp_path):
    ref = workdir(tmp_path / "reference")
    r = run(ref)
    assert r.returncode == 0, r.stdout + r.stderr

    w = workdir(tmp_path / "killed")
    out = w / "results" / "smoke"
    ckpt = out / "runs" / f"{RUN}.h5.ckpt.h5"
    p = subprocess.Popen(command(), cwd=w, env=env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                         start_new_session=True)
    try:
        # Killed in the shear after its first checkpoint, with the specimen finished: a job
        # done and one half-way.
        deadline = time.monotonic() + 600
        while not ("shear" in engine_commands(w) and ckpt.exists() and snakemake_lock.lock_files(str(w))):
            assert p.poll() is None, "the run ended before its shear checkpointed"
            assert time.monotonic() < deadline, "no shear checkpointed"
            time.sleep(0.1)
        os.killpg(p.pid, signal.SIGKILL)
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
        p.wait()
    # The killed jobs leave /proc within moments (a power loss: at the reboot).
    deadline = time.monotonic() + 10
    while snakemake_lock.live_processes(os.path.realpath(w)):
        assert time.monotonic() < deadline, "the killed jobs live on"
        time.sleep(0.05)
    assert snakemake_lock.lock_files(str(w)), "the kill left no lock: nothing tested"
    alone = subprocess.run(command()[2:], cwd=w, env=env(), capture_output=True, text=True, timeout=300)
    assert alone.returncode != 0 and "Directory cannot be locked" in alone.stdout + alone.stderr, \
        "Snakemake alone ran: the stale lock is not what this tests"
    assert not (out / "runs" / f"{RUN}.h5").exists()
    state = out / "states" / "s150.h5"
    prepared = state.stat().st_mtime_ns

    r = run(w)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "removed a stale Snakemake lock" in r.stderr
    assert not snakemake_lock.lock_files(str(w))
    assert state.stat().st_mtime_ns == prepared, "the finished specimen was prepared again"
    assert "resuming from" in (out / "logs" / "shear" / f"{RUN}.log").read_text()
    for rel in ("states/s150.h5", f"runs/{RUN}.h5"):
        a, b = h5_content(ref / "results" / "smoke" / rel), h5_content(out / rel)
        assert a.keys() == b.keys(), rel
        assert [k for k in a if a[k] != b[k]] == [], rel


def test_a_live_snakemake_keeps_its_lock(tmp_path):
    """A process that looks like Snakemake (`python3 .../snakemake`) works in the directory
    that holds the lock: it is named, the lock stays, the status is 2, nothing runs."""
    w = tmp_path / "w"
    (w / ".snakemake" / "locks").mkdir(parents=True)
    lock = w / ".snakemake" / "locks" / "0.input.lock"
    lock.write_text("x\n")
    fake = tmp_path / "bin" / "snakemake"
    fake.parent.mkdir()
    fake.write_text("import time\ntime.sleep(60)\n")
    live = subprocess.Popen([sys.executable, str(fake), "--cores", "1"], cwd=w)
    try:
        deadline = time.monotonic() + 10
        while (live.pid, "Snakemake") not in snakemake_lock.live_processes(os.path.realpath(w)):
            assert time.monotonic() < deadline, "the fake Snakemake is not seen"
            time.sleep(0.05)
        # `false` stands for Snakemake: it must be neither asked to unlock nor run.
        r = subprocess.run([sys.executable, str(HELPER), "false", "--cores", "1"], cwd=w,
                           capture_output=True, text=True)
    finally:
        live.kill()
        live.wait()
    assert r.returncode == 2, r.stderr
    assert f"pid {live.pid} (Snakemake)" in r.stderr and "Left alone" in r.stderr
    assert lock.read_text() == "x\n"


def test_a_stale_lock_is_unlocked_with_the_same_arguments(tmp_path):
    """No live process: `SNAKEMAKE --unlock ARGS` is run (here a stand-in that records its
    arguments and removes the lock), then `SNAKEMAKE ARGS` itself."""
    w = tmp_path / "w"
    (w / ".snakemake" / "locks").mkdir(parents=True)
    (w / ".snakemake" / "locks" / "0.output.lock").write_text("x\n")
    stand_in = tmp_path / "sm"
    stand_in.write_text('#!/bin/sh\nprintf "%s\\n" "$*" >> calls\n[ "$1" = --unlock ] && rm -rf .snakemake/locks\nexit 0\n')
    stand_in.chmod(0o755)
    r = subprocess.run([sys.executable, str(HELPER), str(stand_in), "--configfile", "c.yaml", "--", "t"], cwd=w,
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "removed a stale Snakemake lock" in r.stderr
    assert (w / "calls").read_text().splitlines() == ["--unlock --configfile c.yaml -- t", "--configfile c.yaml -- t"]


def test_no_lock_no_unlock(tmp_path):
    stand_in = tmp_path / "sm"
    stand_in.write_text('#!/bin/sh\nprintf "%s\\n" "$*" >> calls\n')
    stand_in.chmod(0o755)
    r = subprocess.run([sys.executable, str(HELPER), str(stand_in), "-n"], cwd=tmp_path,
                       capture_output=True, text=True)
    assert r.returncode == 0 and r.stderr == ""
    assert (tmp_path / "calls").read_text() == "-n\n"


@pytest.mark.parametrize("argv, expected", [
    (["/usr/bin/python3", "/usr/bin/snakemake", "--cores", "2"], True),
    (["python3", "-u", "-m", "snakemake", "-n"], True),
    (["/usr/bin/python3.11", "-X", "dev", "/usr/local/bin/snakemake"], True),
    (["snakemake", "--unlock"], True),
    (["/usr/bin/python3", "workflow/scripts/snakemake_lock.py", "snakemake", "--cores", "2"], False),
    (["/usr/bin/python3", "-c", "import snakemake"], False),
    (["/bin/bash", "-c", "snakemake --cores 2"], False),
    ([], False),
])
def test_what_counts_as_snakemake(argv, expected):
    assert snakemake_lock.is_snakemake(argv) is expected


def test_the_directory_a_command_line_works_on(tmp_path):
    cwd = str(tmp_path)
    assert snakemake_lock.directory_of(["--cores", "2"], cwd) == os.path.realpath(cwd)
    assert snakemake_lock.directory_of(["-d", "sub", "--cores", "2"], cwd) == os.path.realpath(tmp_path / "sub")
    assert snakemake_lock.directory_of(["--directory=/x"], cwd) == "/x"
    assert snakemake_lock.directory_of(["--", "-d"], cwd) == os.path.realpath(cwd)
