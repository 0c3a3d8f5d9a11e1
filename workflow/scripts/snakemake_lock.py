#!/usr/bin/python3
"""Run Snakemake, first clearing a lock that a killed run left behind.

    snakemake_lock.py snakemake ARGS...      # then runs `snakemake ARGS...` (exec: same pid, same exit status)

Snakemake locks its working directory (.snakemake/locks/) and removes the lock when it ends;
killed outright (SIGKILL, the OOM killer, power loss) it cannot, and every later run of the
same targets stops with "Directory cannot be locked" until `snakemake --unlock`. When there
is a lock, this looks in /proc for a process still working on the directory: a Snakemake
whose working directory (or --directory) it is, or an engine run (crushbox) left running
there by a Snakemake that was killed alone. None: the lock is stale, `snakemake --unlock
ARGS...` removes it, and one line says so. One: its pid is named, the lock is left alone and
the exit status is 2. scripts/run.sh and tests/workflow/test_slurm.sh run Snakemake through
this (docs/workflow.md, "What reruns").
"""
from __future__ import annotations

import os
import subprocess
import sys

PROG = "snakemake_lock"
ENGINE = "crushbox"


def directory_of(args: list[str], cwd: str) -> str:
    """The working directory a Snakemake command line works on: its --directory/-d, relative
    to cwd, or cwd."""
    d = None
    it = iter(args)
    for a in it:
        if a == "--":
            break
        if a in ("-d", "--directory"):
            d = next(it, None)
        elif a.startswith("--directory="):
            d = a.split("=", 1)[1]
        elif a.startswith("-d") and not a.startswith("--"):
            d = a[2:]
    return os.path.realpath(os.path.join(cwd, d) if d else cwd)


def is_snakemake(argv: list[str]) -> bool:
    """A Snakemake command line: `snakemake ...`, `python3 [opts] /usr/bin/snakemake ...` (how
    the kernel starts the Debian script) or `python3 -m snakemake ...`."""
    if not argv:
        return False
    name = os.path.basename(argv[0])
    if name == "snakemake":
        return True
    if not name.startswith("python"):
        return False
    it = iter(argv[1:])
    for a in it:
        if a.startswith("-m"):
            module = a[2:] or next(it, "")
            return module.split(".")[0] == "snakemake"
        if a.startswith("-c"):
            return False
        if a in ("-W", "-X"):
            next(it, None)
        elif not a.startswith("-"):
            return os.path.basename(a) == "snakemake"
    return False


def live_processes(workdir: str, proc: str = "/proc") -> list[tuple[int, str]]:
    """(pid, what) of every other process working on workdir: Snakemake, or the engine."""
    found = []
    me = os.getpid()
    for entry in os.listdir(proc):
        if not entry.isdigit() or int(entry) == me:
            continue
        try:
            with open(os.path.join(proc, entry, "cmdline"), "rb") as f:
                argv = [a.decode(errors="replace") for a in f.read().split(b"\0")[:-1]]
        except OSError:
            continue  # gone
        if is_snakemake(argv):
            what = "Snakemake"
        elif argv and os.path.basename(argv[0]) == ENGINE:
            what = "engine run"
        else:
            continue  # a zombie or kernel thread has no command line
        try:
            cwd = os.path.realpath(os.readlink(os.path.join(proc, entry, "cwd")))
        except FileNotFoundError:
            continue
        except OSError:
            # Another user's process: it may be ours to wait for, so it counts.
            found.append((int(entry), f"{what} (working directory unreadable)"))
            continue
        if cwd == workdir or (what == "Snakemake" and directory_of(argv[1:], cwd) == workdir):
            found.append((int(entry), what))
    return found


def lock_files(workdir: str) -> list[str]:
    locks = os.path.join(workdir, ".snakemake", "locks")
    return sorted(os.listdir(locks)) if os.path.isdir(locks) else []


def clear_stale_lock(cmd: list[str], cwd: str | None = None, proc: str = "/proc") -> int:
    """0 when the directory is free (a stale lock removed), 2 when a live process holds it."""
    cwd = cwd or os.getcwd()
    workdir = directory_of(cmd[1:], cwd)
    locks = lock_files(workdir)
    if not locks:
        return 0
    live = live_processes(workdir, proc)
    if live:
        who = ", ".join(f"pid {pid} ({what})" for pid, what in live)
        print(f"{PROG}: {workdir} is locked ({', '.join(locks)}) and still in use: {who}. Left alone; "
              "wait for it to end or stop it, then run again.", file=sys.stderr)
        return 2
    # --unlock first: a `--` in ARGS would make anything after it a target.
    r = subprocess.run([cmd[0], "--unlock", *cmd[1:]], cwd=cwd, capture_output=True, text=True)
    if r.returncode != 0 or lock_files(workdir):
        sys.stderr.write(r.stdout + r.stderr)
        print(f"{PROG}: could not remove the stale lock of {workdir}", file=sys.stderr)
        return 1
    print(f"{PROG}: removed a stale Snakemake lock ({', '.join(locks)}): no process works on {workdir}, "
          "a killed run left it", file=sys.stderr)
    return 0


def main(argv: list[str]) -> int:
    if not argv:
        print(f"usage: {PROG}.py snakemake ARGS...", file=sys.stderr)
        return 2
    rc = clear_stale_lock(argv)
    if rc != 0:
        return rc
    sys.stdout.flush()
    sys.stderr.flush()
    os.execvp(argv[0], argv)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
