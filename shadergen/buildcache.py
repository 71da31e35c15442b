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
pack. `SHADERGEN_CACHE_DIR` (else `$XDG_CACHE_HOME/shadergen`, else ~/.cache/shadergen)
says where it lives.
"""
from __future__ import annotations

import functools
import hashlib
import json
import os
from pathlib import Path

from . import __version__
from .atomic import Identity, Reuse, Written, write_text
from .pack import PackEntry, build_pack, write_pack_files
from .plan import Plan, Variant

_SUFFIXES = (".j2", ".toml", ".py")


def cache_dir() -> Path:
    d = os.environ.get("SHADERGEN_CACHE_DIR")
    if not d:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(Path.home(), ".cache")
        d = os.path.join(base, "shadergen")
    return Path(d)


def _stats(root: Path, suffixes=_SUFFIXES) -> list[tuple[str, int, int]]:
    out = []
    for dirpath, dirs, files in os.walk(root):
        dirs[:] = sorted(d for d in dirs if d != "__pycache__" and not d.startswith("."))
        for f in sorted(files):
            if f.endswith(suffixes):
                st = os.stat(os.path.join(dirpath, f))
                out.append((os.path.join(dirpath, f), st.st_size, st.st_mtime_ns))
    return out


@functools.cache
def generator_fingerprint() -> str:
    """Of everything that turns a variant into source (computed once a process)."""
    from .resources import targets_root, technique_roots
    h = hashlib.sha256(f"shadergen {__version__}\n".encode())
    for root in [Path(__file__).parent, targets_root(), *technique_roots()]:
        h.update(repr(_stats(root)).encode())
    return h.hexdigest()


def variant_key(v: Variant) -> str:
    params = [(p.name, p.type, p.value, p.uniform) for _, p in sorted(v.params.items())]
    ident = [v.material, v.slot, v.technique.name, v.target.name, v.stage, params]
    return hashlib.sha256((generator_fingerprint() +
                           json.dumps(ident, sort_keys=True)).encode()).hexdigest()


class Record:
    """What the last build of one pack folder wrote (empty when there is none)."""

    def __init__(self, folder: Path):
        self.path = cache_dir() / "packs" / (
            hashlib.sha256(str(folder.resolve()).encode()).hexdigest()[:32] + ".json")
        try:
            data = json.loads(self.path.read_text(encoding="utf-8"))
            self.variants: dict[str, list] = dict(data["variants"])
            self.files: dict[str, list] = dict(data["files"])
        except (OSError, ValueError, KeyError, TypeError):
            self.variants, self.files = {}, {}

    def reusable(self, key: str, file: str) -> tuple[str, Identity] | None:
        """(sha256, identity of the file) recorded for key at `file`, if any."""
        hit, ident = self.variants.get(key), self.files.get(file)
        if isinstance(hit, list) and len(hit) == 2 and hit[0] == file and \
                isinstance(ident, list) and len(ident) == 3:
            return hit[1], tuple(ident)
        return None

    def save(self, keys: dict[str, tuple[str, str]], written: Written) -> None:
        """keys: variant key -> (file, sha256); the files' identities as written."""
        data = {"variants": keys, "files": written.identities}
        try:
            write_text(self.path, json.dumps(data, sort_keys=True, separators=(",", ":")))
        except OSError:
            pass            # a cache that cannot be written costs the next build a render


class ReusedEntry(PackEntry):
    """An unchanged variant: its sha256 from the record; its source rendered only if someone
    asks for it, or if the file it reuses turns out to be gone or changed."""

    def __init__(self, variant: Variant, sha256: str, ident: Identity):
        self.variant, self._sha256, self._ident, self._source = variant, sha256, ident, None

    @property
    def sha256(self) -> str:
        return self._sha256

    @property
    def source(self) -> str:
        if self._source is None:
            from .render import render_variant
            self._source = render_variant(self.variant)
        return self._source

    def file_spec(self) -> Reuse:
        return Reuse(self._ident, lambda: self.source.encode())


def write_plan(plan: Plan, dest: Path, depfile: Path | None = None) -> Written:
    """Render what changed since the last build of dest and write the pack (pack.
    write_pack_files: only changed files are written, a no-op touches nothing)."""
    from .render import render_variant
    record, keys = Record(Path(dest)), {}

    def entry(v: Variant) -> PackEntry:
        key = variant_key(v)
        hit = record.reusable(key, v.file)
        e = ReusedEntry(v, *hit) if hit else PackEntry(v, render_variant(v))
        keys[key] = (v.file, e.sha256)
        return e
    pack = build_pack(plan, entry)
    written = write_pack_files(pack, dest, depfile)
    record.save(keys, written)
    return written
