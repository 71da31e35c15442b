"""Incremental rendering: a variant whose key (buildcache.variant_key) is the one recorded
for its file by the last build of the same pack folder is not rendered again; its file is
reused (atomic.Reuse: hard-linked, inode and mtime kept) and its sha256 is the recorded one.
"""
from __future__ import annotations

import multiprocessing as mp
from pathlib import Path

from . import binaries
from .atomic import Identity, Reuse, Written, read_with_identity
from .buildcache import Record, generator_fingerprint, variant_key
from .pack import PackEntry, build_pack, manifest_text, write_pack_files
from .plan import Plan, Variant


class ReusedEntry(PackEntry):
    """An unchanged variant: its sha256 from the record; its source rendered only if someone
    asks for it, or if the file it reuses turns out to be gone or changed. A compiled form
    (target.toml [binary]) is reused the same way: its bytes are those of the file the last
    build wrote, while that file is still the inode recorded."""

    def __init__(self, variant: Variant, sha256: str, ident: Identity, folder: Path,
                 binary_ident: Identity | None, record: str | None = None):
        self.variant, self._sha256, self._ident, self._source = variant, sha256, ident, None
        self.shipped_binary, self._compiled = None, None
        self._folder, self._binary_ident, self._record = folder, binary_ident, record

    def manifest_record(self) -> str:
        """The record the last build wrote for the same key (the generator's fingerprint,
        interface.py included, and the variant: the same record), else made again."""
        return self._record if self._record is not None else super().manifest_record()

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

    def compiled(self) -> bytes | None:
        if self._compiled is None and binaries.declared(self.variant.target) and \
                self._binary_ident is not None:
            got = read_with_identity(self._folder / binaries.file_for(self.variant))
            if got is not None and got[1] == self._binary_ident:
                self._compiled = got[0]
        return super().compiled()

    def binary_spec(self) -> bytes | Reuse:
        if self._binary_ident is None:
            return super().binary_spec()
        return Reuse(self._binary_ident, super().binary_spec)


def write_plan(plan: Plan, dest: Path, depfile: Path | None = None, jobs: int = 1) -> Written:
    """Render what changed since the last build of dest (in `jobs` processes) and write the
    pack (pack.write_pack_files: only changed files are written, a no-op touches nothing)."""
    record, keys, fingerprint = Record(Path(dest)), {}, generator_fingerprint()
    record_folder = Path(dest).resolve()
    vkeys = [variant_key(v, fingerprint) for v in plan.variants]
    hits = [record.reusable(k, v.file) for k, v in zip(vkeys, plan.variants)]
    todo = [v for v, hit in zip(plan.variants, hits) if hit is None]
    sources, at = iter(render_all(todo, jobs)), iter(range(len(vkeys)))
    old_manifest = _recorded_manifest(record, record_folder) if any(hits) else None

    def entry(v: Variant) -> PackEntry:
        i = next(at)
        if hits[i]:
            bfile = binaries.file_for(v)
            bident = record.files.get(bfile) if bfile else None
            e = ReusedEntry(v, *hits[i], record_folder,
                            tuple(bident) if isinstance(bident, list) else None,
                            _record_in(old_manifest, record.spans.get(vkeys[i]),
                                       v.file, hits[i][0]))
        else:
            e = PackEntry(v, next(sources))
        keys[vkeys[i]] = (v.file, e.sha256)
        return e
    pack = build_pack(plan, entry)
    text, spans = manifest_text(pack)
    written = write_pack_files(pack, dest, depfile, text.encode(), record.files)
    record.save(keys, written, {k: s for k, s in zip(vkeys, spans)})
    return written


def _recorded_manifest(record: Record, folder: Path) -> str | None:
    """The manifest the last build wrote into folder, if it is still that very file."""
    got = read_with_identity(folder / "manifest.json")
    want = record.files.get("manifest.json")
    if got is None or not isinstance(want, list) or list(got[1]) != want:
        return None
    try:
        return got[0].decode("ascii")         # jsonfmt writes ASCII only
    except UnicodeDecodeError:
        return None


def _record_in(manifest: str | None, span, file: str, sha256: str) -> str | None:
    """A variant's record in that manifest at span, if it is one and names file and
    sha256 (anything else: it is made again)."""
    if manifest is None or not (isinstance(span, list) and len(span) == 2 and
                                all(type(x) is int for x in span)):
        return None
    r = manifest[span[0]:span[1]]
    ok = r.startswith("{") and r.endswith("}") and f'"file": "{file}"' in r and \
        f'"sha256": "{sha256}"' in r
    return r if ok else None


# Below this many variants a pool costs more than it saves.
_POOL_MIN = 32


def render_all(variants: list[Variant], jobs: int = 1) -> list[str]:
    """render_variant of each, in order; in `jobs` forked processes when there are enough
    to share (the same function on the same data: byte-identical to jobs=1). Where the
    system cannot fork, one process."""
    from .render import render_variant
    if jobs <= 1 or len(variants) < _POOL_MIN or "fork" not in mp.get_all_start_methods():
        return [render_variant(v) for v in variants]
    global _TODO
    _TODO = variants            # inherited by the forked workers: nothing is pickled in
    try:
        with mp.get_context("fork").Pool(jobs) as pool:
            chunk = max(1, len(variants) // (jobs * 8))
            return pool.map(_render_at, range(len(variants)), chunksize=chunk)
    finally:
        _TODO = []


_TODO: list[Variant] = []


def _render_at(i: int) -> str:
    from .render import render_variant
    return render_variant(_TODO[i])
