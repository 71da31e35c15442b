"""The folder write protocol (shadergen.atomic.write_folder): readers never see a missing or
half-swapped folder, kills leave the old or the new folder whole, stale temporaries are
cleaned by the next write, concurrent writers both succeed, unchanged files keep inodes."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import pytest

from shadergen import atomic


def _version(n: int, files: int = 20) -> dict[str, bytes]:
    """A folder whose every file and its index name one version, so a half swap shows."""
    out = {f"m{i}/f.txt": f"v{n} file {i}\n".encode() for i in range(files)}
    out["index"] = f"v{n}\n".encode()
    return out


def _consistent(path) -> str | None:
    """The version the folder holds, or why it is not one version whole. Read as a reader
    of several files must read (docs/performance.md): through one open handle on the
    folder, so every name is looked up in the same folder whichever swap happens meanwhile;
    a file missing from a folder that the path no longer names is "superseded" (the writer
    deletes what it swapped out: read again), not a fault."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except FileNotFoundError:
        return "missing"
    folder = Path(f"/proc/self/fd/{fd}")
    try:
        v = (folder / "index").read_text().strip()
        names = sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*.txt"))
        for rel in names:
            if not (folder / rel).read_text().startswith(v + " "):
                return f"half-swapped: {rel} not {v}"
        if len(names) != 20:
            raise FileNotFoundError(f"{20 - len(names)} of the files")
    except FileNotFoundError as e:
        if os.stat(path).st_ino != os.fstat(fd).st_ino:
            return "superseded"
        return f"missing: {e.filename or e}"
    finally:
        os.close(fd)
    return v


def test_unchanged_files_keep_inode_and_mtime_and_a_no_op_writes_nothing(tmp_path):
    dest = tmp_path / "pack"
    atomic.write_folder(dest, _version(1))
    before = atomic.scan(dest)
    folder_ino = dest.stat().st_ino
    w = atomic.write_folder(dest, _version(1))
    assert not w.replaced and atomic.scan(dest) == before and dest.stat().st_ino == folder_ino
    files = _version(1)
    files["m3/f.txt"] = b"v1 file 3 changed\n"
    w = atomic.write_folder(dest, files)
    after = atomic.scan(dest)
    assert w.replaced and w.written == ["m3/f.txt"]
    assert {k for k in after if after[k] != before[k]} == {"m3/f.txt"}
    # a Reuse whose inode is gone is written from make()
    files["m4/f.txt"] = atomic.Reuse((0, 0, 0), lambda: b"v1 file 4 remade\n")
    w = atomic.write_folder(dest, files)
    assert w.written == ["m4/f.txt"] and (dest / "m4/f.txt").read_bytes() == b"v1 file 4 remade\n"


def test_what_is_not_asked_for_is_removed_and_permissions_follow_the_umask(tmp_path):
    dest = tmp_path / "pack"
    atomic.write_folder(dest, _version(1))
    (dest / "stray.txt").write_text("x")
    old = os.umask(0o022)
    try:
        atomic.write_folder(dest, _version(1))
    finally:
        os.umask(old)
    assert not (dest / "stray.txt").exists()
    assert (dest.stat().st_mode & 0o777, (dest / "m0").stat().st_mode & 0o777,
            (dest / "index").stat().st_mode & 0o777) == (0o755, 0o755, 0o644)


_WRITER = textwrap.dedent("""
    import sys
    from pathlib import Path
    from shadergen import atomic
    sys.path.insert(0, {tests!r})
    from test_atomic import _version
    import os, time
    real_replace, real_renameat2 = os.replace, atomic._renameat2
    def slow_replace(a, b):       # every step of a swap slowed, so a gap would show
        time.sleep(0.005)
        real_replace(a, b)
    def slow_renameat2(*a):
        time.sleep(0.005)
        return False if {fallback!r} else real_renameat2(*a)
    os.replace, atomic._renameat2 = slow_replace, slow_renameat2
    for n in range({times}):
        atomic.write_folder(Path({dest!r}), _version({versions}[n % len({versions})]))
""")


def _writer(dest, versions, times, fallback=False) -> subprocess.Popen:
    code = _WRITER.format(tests=os.path.dirname(__file__), dest=str(dest), times=times,
                          versions=versions, fallback=fallback)
    return subprocess.Popen([sys.executable, "-c", code])


@pytest.mark.parametrize("fallback", [False, True])
def test_a_polling_reader_never_sees_the_folder_missing_or_half_swapped(tmp_path, fallback):
    """With the exchange, never; the two-rename fallback shows the reader can tell."""
    dest = tmp_path / "pack"
    atomic.write_folder(dest, _version(0))
    bad, stop = [], threading.Event()

    def poll():
        while not stop.is_set():
            got = _consistent(dest)
            if not (got.startswith("v") or got == "superseded"):
                bad.append(got)
    reader = threading.Thread(target=poll)
    reader.start()
    try:
        p = _writer(dest, [1, 2, 3], 40, fallback)
        p.wait(120)
    finally:
        stop.set()
        reader.join()
    assert p.returncode == 0
    assert bad == [] if not fallback else any(b.startswith("missing") for b in bad), bad


def test_two_concurrent_writers_both_succeed_and_leave_one_version_whole(tmp_path):
    dest = tmp_path / "pack"
    procs = [_writer(dest, [k, 3], 26) for k in (1, 2)]
    assert [p.wait(120) for p in procs] == [0, 0]
    assert _consistent(dest) == "v3"
    assert [p.name for p in tmp_path.iterdir()] == ["pack"]


_SLOW_WRITER = textwrap.dedent("""
    import sys, time
    from pathlib import Path
    from shadergen import atomic
    sys.path.insert(0, {tests!r})
    from test_atomic import _version
    files = _version(2)
    for rel in list(files):      # slow makes: a kill lands in the middle of the fill
        b = files[rel]
        files[rel] = atomic.Reuse((0, 0, 0), lambda b=b: (time.sleep(0.01), b)[1])
    print("go", flush=True)
    atomic.write_folder(Path({dest!r}), files)
    print("done", flush=True)
""")


@pytest.mark.parametrize("delay", [0.0, 0.05, 0.12, 0.3])
def test_sigkill_at_any_point_leaves_old_or_new_whole_and_the_next_write_cleans_up(
        tmp_path, delay, monkeypatch):
    dest = tmp_path / "pack"
    atomic.write_folder(dest, _version(1))
    code = _SLOW_WRITER.format(tests=os.path.dirname(__file__), dest=str(dest))
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "go"
    time.sleep(delay)
    p.send_signal(signal.SIGKILL)
    p.wait()
    assert _consistent(dest) in ("v1", "v2")
    monkeypatch.setattr(atomic, "_GRACE_S", 0.0)      # the killed temporary is old enough
    atomic.write_folder(dest, _version(3))
    assert _consistent(dest) == "v3"
    assert [p.name for p in tmp_path.iterdir()] == ["pack"]


def test_a_live_writers_temporary_is_not_cleaned(tmp_path, monkeypatch):
    dest = tmp_path / "pack"
    atomic.write_folder(dest, _version(1))
    live = tmp_path / ".pack.tmp-live"
    live.mkdir()
    fd = atomic._lock(live)
    monkeypatch.setattr(atomic, "_GRACE_S", 0.0)
    try:
        assert atomic.clean_stale(dest) == [] and live.is_dir()
    finally:
        os.close(fd)
    assert atomic.clean_stale(dest) == [live] and not live.exists()


def test_without_renameat2_the_two_rename_fallback_still_swaps(tmp_path, monkeypatch):
    monkeypatch.setattr(atomic, "_renameat2", lambda *a: False)
    dest = tmp_path / "pack"
    atomic.write_folder(dest, _version(1))
    atomic.write_folder(dest, _version(2))
    assert _consistent(dest) == "v2" and [p.name for p in tmp_path.iterdir()] == ["pack"]
