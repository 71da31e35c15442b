"""`json.dumps(obj, indent=2, sort_keys=True)`, byte for byte, at about twice its speed: with
an indent the standard library falls back to its pure-Python encoder, and a pack's manifest
is megabytes of it (docs/performance.md). tests/test_speedups.py checks the equality."""
from __future__ import annotations

import json
from json.encoder import encode_basestring_ascii as _string

_WORDS = {True: "true", False: "false", None: "null"}
_INF = float("inf")


class Encoded(list):
    """A list whose items are already encoded (each as `_encode(item, indent)` wrote it),
    spliced in as they are: a pack's manifest reuses the variant records of the last build
    (shadergen.incremental). Only valid at the indent its items were encoded for."""

    def __init__(self, items, indent: str):
        super().__init__(items)
        self.indent = indent


def _encode(o, ind: str) -> str:
    t = type(o)
    if t is str:
        return _string(o)
    if t is Encoded:
        inner = ind + "  "
        if inner != o.indent:
            raise ValueError("Encoded items spliced at another indent than theirs")
        return "[" + ",".join([inner + x for x in o]) + ind + "]" if o else "[]"
    if t is dict:
        if not o:
            return "{}"
        inner = ind + "  "
        return "{" + ",".join([f"{inner}{_string(k)}: {_encode(o[k], inner)}"
                               for k in sorted(o)]) + ind + "}"
    if t is list or t is tuple:
        if not o:
            return "[]"
        inner = ind + "  "
        return "[" + ",".join([inner + _encode(x, inner) for x in o]) + ind + "]"
    if t is float and o == o and -_INF < o < _INF:
        return float.__repr__(o)
    if t is int:
        return int.__repr__(o)
    if o is True or o is False or o is None:
        return _WORDS[o]
    return json.dumps(o, indent=2, sort_keys=True)     # anything else: as json spells it


def dumps(obj) -> str:
    """json.dumps(obj, indent=2, sort_keys=True) (string keys, as a manifest has)."""
    return _encode(obj, "\n")


def item_at(obj, indent: str) -> str:
    """How dumps spells obj as an item of a list at `indent` (for Encoded)."""
    return _encode(obj, indent)
