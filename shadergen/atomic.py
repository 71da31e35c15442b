"""Writing outputs atomically: a reader (or a build that fails or is killed half-way) sees the
old file or folder or the new one, never a part of either, and never neither.

The folder protocol (`write_folder`, used by every pack build; docs/performance.md):

1. Stale temporaries of dead builds (`.<name>.tmp-*` beside the folder, and the `.old-*`
   of the previous protocol) are removed: a live build holds an exclusive `flock` on its
   temporary folder, which the kernel releases when the process dies however it dies, so
   "stale" is exactly "its lock can be taken" (no pid files, no pid reuse).
2. If the folder already holds exactly the wanted files (same set of paths; a reused file is
   the very inode expected, a given one has the same bytes), nothing is written: no file,
   mtime or inode changes (a no-op rebuild; ninja's `restat` prunes what depends on it).
3. Otherwise a new folder `.<name>.tmp-<random>` is filled beside it: files whose bytes are
   unchanged are hard links to the current ones (their inode and mtime survive the rebuild;
   each link is checked to be the inode that was read, so a concurrent swap cannot slip a
   foreign file in), the others are written fresh with the umask's permissions.
4. The new folder is swapped in with one `renameat2(RENAME_EXCHANGE)` (Linux, via ctypes):
   the path names the old folder until the instant it names the new one. A first build
   uses `RENAME_NOREPLACE`, and falls back to an exchange if a concurrent build got there
   first, so two builds never fail with "Directory not empty": the last swap wins, and each
   build deletes only the folder it swapped out.
5. What was swapped out is deleted (a big folder by a detached process, so the build does
   not wait on thousands of unlinks); a kill before that leaves a stale temporary (step 1).

Elsewhere (macOS, Windows, or a file system without RENAME_EXCHANGE) step 4 is two renames
(old folder aside, new one in), so for that instant a reader can find the folder missing; a
failure between them puts the old folder back. Nothing is fsync'ed: the protocol is about
what concurrent readers and killed processes see, not about power loss.

New files get the permissions the umask gives (tempfile's 0600/0700 are not what a user
expects of a pack); a rewritten file keeps its own mode, and a symbolic link keeps pointing
where it did (the file or folder it names is replaced).
"""
from __future__ import annotations

import errno
import os
import stat
import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

try:
    import fcntl
except ImportError:          # Windows: no flock; stale temporaries are then left alone
    fcntl = None


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_text(path: str | Path, text: str) -> Path:
    """Replace (or create) the file at path with text; a read-only file is refused, as an
    in-place write would be (the folder being writable is no licence)."""
    path = Path(path)
    if path.is_symlink():
        path = path.resolve()
    if path.exists() and not path.is_file():     # `--depfile /dev/null` as root would
        raise IsADirectoryError(errno.EISDIR if path.is_dir() else errno.EINVAL,  # replace
                                "not a regular file: refusing to replace it", str(path))
    if path.exists() and not path.stat().st_mode & 0o222:
        raise PermissionError(13, "the file is read-only", str(path))
    path.parent.mkdir(parents=True, exist_ok=True)
    mode = path.stat().st_mode & 0o7777 if path.exists() else 0o666 & ~_umask()
    return _replace(path, text.encode("utf-8"), mode)


def write_bytes(path: str | Path, data: bytes) -> Path:
    """Create or replace a file atomically with data (a cache entry: no mode kept)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return _replace(path, data, None)


def _replace(path: Path, data: bytes, mode: int | None) -> Path:
    """Write data to a temporary file beside path, then rename it over path (a reader sees
    the old file or the new one, never a part); the temporary is removed on any failure."""
    import tempfile
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        if mode is not None:
            os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise
    return path


def write_if_changed(path: str | Path, text: str) -> bool:
    """write_text, unless the file already holds exactly text (then nothing is touched:
    a no-op build leaves every mtime); True when written."""
    try:
        p = Path(path)
        if p.is_file() and p.read_text(encoding="utf-8") == text:
            return False
    except (OSError, ValueError):
        pass
    write_text(path, text)
    return True


# --- the folder protocol ----------------------------------------------------------------

Identity = tuple[int, int, int]        # (inode, size, mtime_ns): a file as it was last seen


def identity(st: os.stat_result) -> Identity:
    return (st.st_ino, st.st_size, st.st_mtime_ns)


@dataclass(frozen=True)
class Reuse:
    """A file the caller believes the folder already holds as inode `ident` (an earlier
    build's record); `make()` gives its bytes should that not be so (then it is written)."""
    ident: Identity
    make: Callable[[], bytes]


@dataclass
class Written:
    """What write_folder did: the folder, whether it was replaced (False: a no-op), the
    paths written fresh, and every file's identity as it now is (for the next build)."""
    folder: Path
    replaced: bool
    written: list[str]
    identities: dict[str, Identity]


def scan(folder: Path) -> dict[str, Identity] | None:
    """Every regular file under folder (relative POSIX path -> identity); None if the folder
    is missing or holds anything but folders and regular files (then it is rebuilt)."""
    out: dict[str, Identity] = {}
    todo = [("", str(folder))]
    try:
        while todo:
            rel, path = todo.pop()
            with os.scandir(path) as it:
                for e in it:
                    name = f"{rel}{e.name}"
                    if e.is_dir(follow_symlinks=False):
                        todo.append((name + "/", e.path))
                    elif e.is_file(follow_symlinks=False):
                        out[name] = identity(e.stat(follow_symlinks=False))
                    else:
                        return None
    except (FileNotFoundError, NotADirectoryError):
        return None
    return out


def read_with_identity(path: Path) -> tuple[bytes, Identity] | None:
    """A regular file's bytes and identity (never blocking on a FIFO put in its place)."""
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError:
        return None
    with os.fdopen(fd, "rb") as f:
        st = os.fstat(fd)
        return (f.read(), identity(st)) if stat.S_ISREG(st.st_mode) else None


def _unchanged(dest: Path, files: Mapping[str, object], now: dict[str, Identity],
               ignore: frozenset[str]) -> bool:
    if set(now) - ignore != set(files):
        return False
    for rel, spec in files.items():
        if isinstance(spec, Reuse):
            if spec.ident != now[rel]:
                return False
        else:
            got = read_with_identity(dest / rel)
            if got is None or got[0] != spec or got[1] != now[rel]:
                return False
    return True


# renameat2 flags (linux/fs.h)
_RENAME_NOREPLACE, _RENAME_EXCHANGE = 1, 2
_AT_FDCWD = -100


def _renameat2(src: Path, dst: Path, flags: int) -> bool:
    """renameat2(2); False where the platform or the file system has no such call."""
    if not sys.platform.startswith("linux"):
        return False
    import ctypes
    libc = _libc()
    fn = getattr(libc, "renameat2", None)
    if fn is None:
        return False
    if fn(_AT_FDCWD, os.fsencode(src), _AT_FDCWD, os.fsencode(dst), flags) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP):
        return False
    raise OSError(err, os.strerror(err), str(dst))


_LIBC = None


def _libc():
    global _LIBC
    import ctypes
    if _LIBC is None:
        _LIBC = ctypes.CDLL(None, use_errno=True)
    return _LIBC


def swap_in(tmp: Path, dest: Path) -> None:
    """Make `dest` name the folder `tmp` names, in one step where the system allows; the
    folder dest named before (if any) is left at `tmp` for the caller to delete."""
    for _ in range(100):          # each turn is a race lost to a concurrent build
        try:
            if _renameat2(tmp, dest, _RENAME_EXCHANGE):
                return
            break                 # no exchange here: the fallback below
        except FileNotFoundError:  # no dest yet: take the name if nobody else has
            pass
        try:
            if _renameat2(tmp, dest, _RENAME_NOREPLACE):
                return            # nothing was swapped out: tmp is gone
            break
        except FileExistsError:
            continue
    _two_renames(tmp, dest)


def _two_renames(tmp: Path, dest: Path) -> None:
    """The portable swap: for an instant dest is missing; a failure puts the old one back."""
    aside = tmp.with_name(tmp.name + "-old")
    had = dest.exists()
    if had:
        os.replace(dest, aside)
    try:
        os.replace(tmp, dest)
    except BaseException:
        if had:
            os.replace(aside, dest)
        raise
    if had:
        os.replace(aside, tmp)


def _lock(folder: Path) -> int | None:
    """Hold an exclusive flock on folder (released by the kernel when we die)."""
    if fcntl is None:
        return None
    fd = os.open(folder, os.O_RDONLY)
    fcntl.flock(fd, fcntl.LOCK_EX)
    return fd


# A temporary is locked within microseconds of its creation; one younger than this may be
# a live build's that has not taken its lock yet.
_GRACE_S = 2.0


def clean_stale(dest: Path) -> list[Path]:
    """Delete the temporaries that dead builds of dest left beside it; returns them."""
    import shutil
    removed = []
    if fcntl is None:
        return removed
    try:
        entries = list(os.scandir(dest.parent))
    except OSError:
        return removed
    for e in entries:
        if not (e.name.startswith(f".{dest.name}.tmp-") or
                e.name.startswith(f".{dest.name}.old-")) or \
                not e.is_dir(follow_symlinks=False):
            continue
        try:
            fd = os.open(e.path, os.O_RDONLY)
        except OSError:
            continue
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            young = time.time() - os.fstat(fd).st_mtime < _GRACE_S
        except OSError:          # a live build's
            young = True
        if young:
            os.close(fd)
            continue
        shutil.rmtree(e.path, ignore_errors=True)
        os.close(fd)
        removed.append(Path(e.path))
    return removed


def _link_or_write(src: Path, dst: Path, want: Identity | None, make: Callable[[], bytes],
                   mode: int) -> bool:
    """Hard-link src to dst if src is still inode `want`, else write make()'s bytes;
    True when written fresh."""
    if want is not None:
        try:
            os.link(src, dst, follow_symlinks=False)
            if identity(os.lstat(dst)) == want:
                return False
            os.unlink(dst)       # the name was swapped under us: not the file we meant
        except OSError:
            pass
    with open(dst, "xb") as f:
        f.write(make())
    os.chmod(dst, mode)
    return True


def write_folder(dest: str | Path, files: Mapping[str, bytes | Reuse],
                 ignore: frozenset[str] = frozenset()) -> Written:
    """Make the folder dest hold exactly `files` (relative POSIX path -> bytes, or a Reuse
    of the file an earlier build wrote there), by the protocol above. Paths in `ignore` (a
    depfile the caller writes into the folder afterwards) do not make a folder differ; a
    swap drops them."""
    dest = Path(dest)
    if dest.is_symlink():            # replace the folder the link names; the link stays
        dest = dest.resolve()
    import shutil
    import tempfile
    dest.parent.mkdir(parents=True, exist_ok=True)
    clean_stale(dest)
    now = scan(dest)
    if now is not None and _unchanged(dest, files, now, ignore):
        return Written(dest, False, [], {k: v for k, v in now.items() if k not in ignore})
    now = now or {}
    tmp = Path(tempfile.mkdtemp(dir=dest.parent, prefix=f".{dest.name}.tmp-"))
    lock = _lock(tmp)
    try:
        umask = _umask()
        os.chmod(tmp, 0o777 & ~umask)
        written, made = [], {""}
        for rel in sorted(files):
            spec = files[rel]
            parent = rel.rpartition("/")[0]
            if parent not in made:             # mkdir applies the umask itself
                (tmp / parent).mkdir(parents=True, exist_ok=True)
                made.add(parent)
            if isinstance(spec, Reuse):
                want, make = spec.ident, spec.make
            else:
                got = read_with_identity(dest / rel) if rel in now else None
                want = got[1] if got is not None and got[0] == spec else None
                make = (lambda b=spec: b)
            if _link_or_write(dest / rel, tmp / rel, want, make, 0o666 & ~umask):
                written.append(rel)
        identities = scan(tmp) or {}
        swap_in(tmp, dest)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    finally:
        if lock is not None:
            os.close(lock)
    _delete(tmp, len(now))                      # now the folder dest named before
    return Written(dest, True, written, identities)


# Deleting a folder of this many files or more is left to a detached process: on some file
# systems it costs seconds (a 1,000-material pack's rmdirs), and nobody waits on it.
_DELETE_AWAY = 512


def _delete(folder: Path, files: int) -> None:
    """Delete a swapped-out folder; a big one in the background (if that process dies, the
    folder is a stale temporary that the next build removes: step 1)."""
    import shutil
    if files >= _DELETE_AWAY:
        import subprocess
        try:
            subprocess.Popen([sys.executable, "-c", "import shutil, sys; "
                              "shutil.rmtree(sys.argv[1], ignore_errors=True)", str(folder)],
                             stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL, start_new_session=True,
                             close_fds=True)
            return
        except OSError:
            pass
    shutil.rmtree(folder, ignore_errors=True)


def replace_folder(dest: str | Path, fill: Callable[[Path], None]) -> Path:
    """Build a folder with fill(folder) and swap it in for dest by the protocol above (every
    file reused where its bytes are unchanged); on any failure dest is left as it was."""
    import tempfile
    with tempfile.TemporaryDirectory() as staging:
        fill(Path(staging))
        files = {rel: (Path(staging) / rel).read_bytes()
                 for rel in (scan(Path(staging)) or {})}
    return write_folder(dest, files).folder


__all__ = ["Reuse", "Written", "clean_stale", "identity", "replace_folder", "scan",
           "swap_in", "write_folder", "write_text"]
