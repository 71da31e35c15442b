"""Incremental builds: a variant whose inputs are unchanged since the last build of the same
pack folder is not rendered again; its file is reused (atomic.Reuse) and its sha256 taken
from the record of that build.

The key of a variant is everything its source depends on: the generator (shadergen's own
Python, every template and declaration under the technique and target roots, by path, size
and mtime, as make and ninja judge files) and the variant itself (material, slot, technique,
target, stage, parameters). The record of a pack (`<cache>/packs/<hash of its folder>.json`)
maps keys to (file, sha256) and files to the identity (inode, size, mtime) they had when
written; a file is reused only while it is still that inode, so an edited or replaced
pack is rebuilt. The record is a cache: deleting it costs one full render, never a wrong
pack.

A whole build is recorded too (`<cache>/builds/<hash of the request>.json`): the request
(source, options, generator), the files the front end read with their size and mtime, the
pack folder and what the build printed about it. When all of that still holds and the
folder is still exactly what that build wrote, `shadergen build` returns at once without
parsing anything (a no-op rebuild). A source modified within the same clock tick as the
build read it could be missed by its mtime, so such a record ("racy", as git calls it) is
not trusted. `SHADERGEN_CACHE_DIR` (else `$XDG_CACHE_HOME/shadergen`, else ~/.cache/shadergen)
says where it lives.
"""
from __future__ import annotations

import hashlib
import json
import os
import time
from pathlib import Path

from . import __version__
from .atomic import Identity, Written, scan, write_if_changed, write_text

# What a source is made from: the engine's Python, and the templates and declarations of
# the technique and target folders (their .py files, references, inputs, runners and tests,
# make no source).
# A target's interface.py makes its programs' manifest records (bindings.interface), which a
# rebuild reuses (incremental.ReusedEntry.manifest_record).
_ENGINE, _DATA = (".py",), (".j2", ".toml", "interface.py")


def cache_dir() -> Path:
    d = os.environ.get("SHADERGEN_CACHE_DIR")
    if not d:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(Path.home(), ".cache")
        d = os.path.join(base, "shadergen")
    return Path(d)


def _stats(root: str, suffixes: tuple[str, ...], out: list) -> list:
    with os.scandir(root) as it:
        entries = sorted(it, key=lambda e: e.name)
    for e in entries:
        if e.name.startswith(".") or e.name == "__pycache__":
            continue
        if e.is_dir():
            _stats(e.path, suffixes, out)
        elif e.name.endswith(suffixes):
            st = e.stat()
            out.append((e.path, st.st_size, st.st_mtime_ns))
    return out


def generator_fingerprint() -> str:
    """Of everything that turns a variant into source, as the files are now (a few hundred
    stat calls: taken once a build, never cached across builds, so a template edited
    between two builds of one process is seen)."""
    from .resources import targets_root, technique_roots
    h = hashlib.sha256(f"shadergen {__version__}\n".encode())
    h.update(repr(_stats(os.path.dirname(__file__), _ENGINE, [])).encode())
    for root in (targets_root(), *technique_roots()):
        h.update(repr(_stats(str(root), _DATA, [])).encode())
    return h.hexdigest()


def variant_key(v, fingerprint: str) -> str:
    """Of a plan.Variant: everything its source depends on."""
    params = [(p.name, p.type, p.value, p.uniform) for _, p in sorted(v.params.items())]
    ident = [v.material, v.slot, v.technique.name, v.target.name, v.stage, params,
             v.precision]                     # the mode's defines are baked into the source
    return hashlib.sha256((fingerprint + json.dumps(ident, sort_keys=True)).encode()
                          ).hexdigest()


def _record_path(kind: str, what: str) -> Path:
    return cache_dir() / kind / (hashlib.sha256(what.encode()).hexdigest()[:32] + ".json")


def _load(path: Path) -> dict:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def _save(path: Path, data: dict) -> None:
    try:
        write_text(path, json.dumps(data, sort_keys=True, separators=(",", ":")))
    except OSError:
        pass            # a cache that cannot be written costs the next build some work


class Record:
    """What the last build of one pack folder wrote (empty when there is none)."""

    def __init__(self, folder: Path):
        self.path = _record_path("packs", str(folder.resolve()))
        data = _load(self.path)
        try:
            self.variants: dict[str, list] = dict(data["variants"])
            self.files: dict[str, list] = dict(data["files"])
            # key -> [start, end] of its record in the manifest.json it wrote (pack.manifest_text)
            self.spans: dict[str, list] = dict(data.get("spans", {}))
        except (KeyError, TypeError, ValueError):
            self.variants, self.files, self.spans = {}, {}, {}

    def reusable(self, key: str, file: str) -> tuple[str, Identity] | None:
        """(sha256, identity of the file) recorded for key at `file`, if any."""
        hit, ident = self.variants.get(key), self.files.get(file)
        if isinstance(hit, list) and len(hit) == 2 and hit[0] == file and \
                isinstance(ident, list) and len(ident) == 3:
            return hit[1], tuple(ident)
        return None

    def save(self, keys: dict[str, tuple[str, str]], written: Written,
             spans: dict[str, tuple[int, int]]) -> None:
        """keys: variant key -> (file, sha256); the files' identities as written; spans:
        key -> where its record lies in the manifest written."""
        _save(self.path, {"variants": keys, "files": written.identities, "spans": spans})


# --- whole builds --------------------------------------------------------------------------

_RACY_NS = 100_000_000      # a source this close to the build's start may have changed unseen


def request_key(request: dict) -> str:
    """The identity of a build request (its options as given, with the generator's)."""
    return hashlib.sha256(json.dumps([generator_fingerprint(), request], sort_keys=True,
                                     default=str).encode()).hexdigest()


def _stat(path: str) -> list[int] | None:
    try:
        st = os.stat(path)
    except OSError:
        return None
    return [st.st_size, st.st_mtime_ns]


def unchanged_build(key: str, depfile: Path | None) -> dict | None:
    """The record of the last build of this request when nothing it depends on changed
    since and its pack folder is as it left it; its depfile is put back if a build system
    took it away (ninja deletes what it read). None: build."""
    b = _load(_record_path("builds", key))
    try:
        if b.get("request") != key or not b["clean"]:
            return None
        started = b["started_ns"]
        for path, st in b["sources"]:
            if st[1] + _RACY_NS > started or _stat(path) != st:
                return None
        folder = Path(b["folder"])
        now = scan(folder)
        if now is None:
            return None
        now = {k: list(v) for k, v in now.items() if k != b["depfile_in_pack"]}
        if now != Record(folder).files:
            return None
        if depfile is not None:
            write_if_changed(depfile, b["depfile_text"])
    except (KeyError, TypeError, ValueError, IndexError):
        return None
    return b


def record_build(key: str, started_ns: int, sources: list[str], folder: Path,
                 summary: dict, clean: bool, depfile: Path | None, depfile_in_pack: str | None,
                 depfile_text: str | None) -> None:
    """Remember a successful build for unchanged_build (sources: every file it read)."""
    stats = [(p, _stat(p)) for p in sorted(set(sources))]
    if any(st is None for _, st in stats):
        return
    _save(_record_path("builds", key), {
        "request": key, "started_ns": started_ns, "sources": stats,
        "folder": str(folder), "summary": summary, "clean": clean,
        "depfile": None if depfile is None else str(depfile),
        "depfile_in_pack": depfile_in_pack, "depfile_text": depfile_text})


def _command_key(argv: list[str]) -> str:
    return hashlib.sha256(json.dumps([generator_fingerprint(), os.getcwd(), argv]
                                     ).encode()).hexdigest()


def record_command(argv: list[str], build_key: str, said: str) -> None:
    """Remember that this command line made the build recorded as build_key and printed
    `said` (for unchanged_command)."""
    _save(_record_path("commands", _command_key(argv)),
          {"argv": argv, "build": build_key, "said": said})


def unchanged_command(argv: list[str]) -> str | None:
    """What to print if the command line argv (`build ...`, run in this folder) was run
    before and its build is unchanged (unchanged_build); None: run it."""
    c = _load(_record_path("commands", _command_key(argv)))
    if c.get("argv") != argv or not isinstance(c.get("build"), str):
        return None
    b = _load(_record_path("builds", c["build"]))
    depfile = b.get("depfile")
    if unchanged_build(c["build"], None if depfile is None else Path(depfile)) is None:
        return None
    return c.get("said") if isinstance(c.get("said"), str) else None


def now_ns() -> int:
    return time.time_ns()
