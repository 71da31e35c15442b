"""#15, not atomic: `shadergen build` processes replacing one pack while a reader polls it,
and builds killed with SIGKILL at several points, against the write protocol (atomic.py).

What a reader must always find at the pack's path: a whole pack, the old one or the new one
(manifest.json and exactly the files it lists, each with the bytes its sha256 says), never a
missing folder and never a mix. A killed build leaves the old or the new pack whole, and the
next build removes what it left. The builds are real CLI processes; the kill points are
reached by wrapping atomic's own steps in the child (it kills itself there with SIGKILL,
which no handler can intercept).
"""
from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from shadergen.testing import EXAMPLES

SCENE = str(EXAMPLES / "skin_extra.sg")          # 28 files, a build in well under a second
VERSIONS = {"A": ["--target", "glsl", "--target", "opencl"], "B": []}

# A build whose atomic steps can be slowed (so two builds overlap, and a rename's gap would
# be seen) or end in SIGKILL
_BUILD = r"""
import os, signal, sys, time
import shadergen.atomic as a
kill, slow = os.environ.get("SG_KILL_AT", ""), float(os.environ.get("SG_SLOW_SWAP", "0"))
def die(point):
    if kill == point:
        os.kill(os.getpid(), signal.SIGKILL)
files = [0]
real_write, real_swap = a._link_or_write, a.swap_in
def link_or_write(*args):
    files[0] += 1
    die(f"fill-{files[0]}")
    return real_write(*args)
def swap_in(tmp, dest):
    die("before-swap")
    time.sleep(slow)
    real_swap(tmp, dest)
    die("after-swap")
real_replace = os.replace
def replace(*args, **kw):      # a rename slowed: a two-rename swap would show its gap
    real_replace(*args, **kw)
    time.sleep(slow)
a._link_or_write, a.swap_in, os.replace = link_or_write, swap_in, replace
from shadergen.cli import main
sys.argv = ["shadergen", "build", *sys.argv[1:]]
main()
"""


def build(out: Path, version: str, kill_at: str = "", slow: float = 0.0,
          wait: bool = True):
    env = dict(os.environ, SG_KILL_AT=kill_at, SG_SLOW_SWAP=str(slow))
    p = subprocess.Popen([sys.executable, "-c", _BUILD, SCENE, "--out", str(out), "-q",
                          *VERSIONS[version]], env=env, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    if wait:
        p.communicate(timeout=120)
    return p


def whole(folder: Path) -> str | None:
    """'A' or 'B' when folder holds that version whole, 'retired' when the folder read was
    swapped out and deleted under the reader (it then reads again), None when it is
    missing or a mix. Read through one folder descriptor, as a careful reader does."""
    try:
        fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    except FileNotFoundError:
        return None
    try:
        got = _version(fd)
        if got is None and os.stat(folder).st_ino != os.fstat(fd).st_ino:
            return "retired"         # swapped out and being deleted: no longer the path's
        return got
    finally:
        os.close(fd)


def _version(fd: int) -> str | None:
    root = f"/proc/self/fd/{fd}"
    try:
        m = json.loads(_read(fd, "manifest.json"))
        listed = {v["file"]: v["sha256"] for v in m["variants"]}
        listed.update((v["binary"]["file"], v["binary"]["sha256"])     # compiled forms
                      for v in m["variants"] if v.get("binary"))
        for rel, sha in listed.items():
            if hashlib.sha256(_read(fd, rel)).hexdigest() != sha:
                return None
        present = {os.path.relpath(os.path.join(d, f), root)
                   for d, _, fs in os.walk(root) for f in fs}
    except (OSError, ValueError):
        return None
    if present != set(listed) | set(m.get("support", [])) | {"manifest.json"}:
        return None
    return "A" if m["targets"] == ["glsl", "opencl"] else "B"


def _read(dir_fd: int, rel: str) -> bytes:
    fd = os.open(rel, os.O_RDONLY, dir_fd=dir_fd)
    try:
        with os.fdopen(fd, "rb", closefd=False) as f:
            return f.read()
    finally:
        os.close(fd)


def leftovers(out: Path) -> list[str]:
    return sorted(p.name for p in out.iterdir() if p.name != "skin_extra")


def age(out: Path) -> None:
    """Make what killed builds left look old: the protocol spares temporaries younger than
    its grace period (a live build's that has not taken its lock yet)."""
    past = time.time() - 60
    for p in out.iterdir():
        if p.name != "skin_extra":
            os.utime(p, (past, past))


@pytest.mark.slow
def test_two_builds_and_a_polling_reader_see_only_whole_packs(tmp_path):
    out = tmp_path / "out"
    assert build(out, "A").returncode == 0
    seen: dict[str, int] = {}
    stop = threading.Event()

    def reader():
        while not stop.is_set():
            got = whole(out / "skin_extra")
            seen[str(got)] = seen.get(str(got), 0) + 1
    t = threading.Thread(target=reader)
    t.start()
    try:
        for _ in range(4):      # two builds at once, their swaps slowed so that they overlap
            a = build(out, "A", slow=0.3, wait=False)
            b = build(out, "B", slow=0.3, wait=False)
            for p in (a, b):
                _, err = p.communicate(timeout=120)
                assert p.returncode == 0, err        # never "Directory not empty"
    finally:
        stop.set()
        t.join()
    assert seen.get("A", 0) + seen.get("B", 0) > 20, seen     # the reader did poll
    assert "None" not in seen, seen                           # never missing, never a mix
    assert whole(out / "skin_extra") in ("A", "B")
    assert leftovers(out) == []                 # each build removed what it swapped out


KILL_POINTS = {"fill-2": "A", "fill-20": "A", "before-swap": "A", "after-swap": "B"}


@pytest.mark.parametrize("point", [p if p in ("fill-2", "after-swap") else
                                   pytest.param(p, marks=pytest.mark.slow)
                                   for p in sorted(KILL_POINTS)])
def test_a_build_killed_leaves_a_whole_pack_and_the_next_build_cleans_up(tmp_path, point):
    out = tmp_path / "out"
    assert build(out, "A").returncode == 0
    p = build(out, "B", kill_at=point)
    assert p.returncode == -signal.SIGKILL, p.stderr      # it was killed there
    assert whole(out / "skin_extra") == KILL_POINTS[point]    # the old or the new, whole
    assert leftovers(out), "a killed build leaves its temporary (the test's premise)"
    age(out)
    assert build(out, "B").returncode == 0
    assert whole(out / "skin_extra") == "B"
    assert leftovers(out) == []                           # cleaned by the next build


def test_a_killed_first_build_leaves_no_pack_and_no_half_pack(tmp_path):
    out = tmp_path / "out"
    p = build(out, "B", kill_at="fill-5")
    assert p.returncode == -signal.SIGKILL
    assert not (out / "skin_extra").exists()              # nothing, rather than a part
    age(out)
    assert build(out, "A").returncode == 0 and whole(out / "skin_extra") == "A"
    assert leftovers(out) == []
