"""Parsed modules kept across builds: a file whose bytes (and name) are those of an earlier
clean parse is not parsed again but unpickled from the build cache (buildcache.cache_dir),
so a rebuild after editing one of many imported files parses that one file. Files with
syntax errors are always parsed (their diagnostics stay fresh). The key holds the parser's
own code, so a changed grammar or AST builder misses."""
from __future__ import annotations

import functools
import hashlib
import os
import pickle

from .parser import parse_recovering


@functools.cache
def _code_key() -> bytes:
    h = hashlib.sha256()
    folder = os.path.dirname(__file__)
    for name in sorted(os.listdir(folder)):
        if name.endswith(".py"):
            with open(os.path.join(folder, name), "rb") as f:
                h.update(name.encode() + b"\0" + f.read())
    return h.digest()


def parse_cached(text: str, file: str):
    """parse_recovering(text, file), from the cache when this exact file parsed cleanly."""
    from ..buildcache import cache_dir
    key = hashlib.sha256(_code_key() + file.encode() + b"\0" + text.encode()).hexdigest()
    path = cache_dir() / "ast" / key[:2] / f"{key}.pickle"
    try:
        with open(path, "rb") as f:
            return pickle.load(f), []
    except Exception:        # missing, truncated or from another Python: parse it
        pass
    mod, diags = parse_recovering(text, file)
    if mod is not None and not diags:
        try:
            from ..atomic import write_bytes
            write_bytes(path, pickle.dumps(mod, protocol=pickle.HIGHEST_PROTOCOL))
        except (OSError, pickle.PicklingError, RecursionError):
            pass
    return mod, diags
