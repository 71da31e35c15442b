"""`validate --changed-only`: a case (one material slot on its backends) whose sources,
inputs and settings are those of an earlier passing run is not run again, and is counted.

The key of a case is the validator's own fingerprint (shadergen's Python, and every file of
the technique and target folders: references, input generators, runners, declarations)
with the size, seed, devices and error budget, and for each of its programs the target,
the sha256 of the source as it is (a pack may be edited), the technique and the parameter
values. A pass is recorded as an empty file named by the key under the build cache
(buildcache.cache_dir()/validated); a failure records nothing. What the key cannot see is
the machine: a new driver or PoCL version on the same device name is not a change.
"""
from __future__ import annotations

import hashlib
import json

from .buildcache import _stats, cache_dir, generator_fingerprint


def validation_fingerprint() -> str:
    from .resources import targets_root, technique_roots
    h = hashlib.sha256(generator_fingerprint().encode())
    for root in (targets_root(), *technique_roots()):
        h.update(repr(_stats(str(root), (".py",), [])).encode())
    return h.hexdigest()


def _groups(pack, targets) -> dict[tuple[str, str], list]:
    """The cases of validate._groups (one place would be nicer: that one is validation's)."""
    from .validate import _groups as groups
    return groups(pack, targets)


def case_key(entries, size, seed, devices, budget, fingerprint: str) -> str:
    progs = sorted([e.variant.target.name, e.sha256, e.variant.technique.name,
                    {k: p.value for k, p in sorted(e.variant.params.items())}]
                   for e in entries)
    return hashlib.sha256(json.dumps(
        [fingerprint, list(size), seed, sorted((devices or {}).items()), budget, progs],
        sort_keys=True, default=str).encode()).hexdigest()


def split_unchanged(pack, size, targets, seed, devices) -> tuple[list, int, dict]:
    """(entries still to validate, how many cases are unchanged since a pass, the key of
    each case to run, by (material, slot))."""
    fingerprint, keep, unchanged, keys = validation_fingerprint(), set(), 0, {}
    for where, entries in _groups(pack, targets).items():
        key = case_key(entries, size, seed, devices, pack.error_budget, fingerprint)
        if (cache_dir() / "validated" / key).is_file():
            unchanged += 1
        else:
            keep.update(id(e) for e in entries)
            keys[where] = key
    return [e for e in pack.entries if id(e) in keep], unchanged, keys


def record_passed(report, keys: dict) -> None:
    """Remember every case of report that passed with all its backends run."""
    folder = cache_dir() / "validated"
    for c in report.cases:
        key = keys.get((c.material, c.slot))
        if key and c.ok and all(b.status == "ok" for b in c.backends):
            try:
                folder.mkdir(parents=True, exist_ok=True)
                (folder / key).touch()
            except OSError:
                return
