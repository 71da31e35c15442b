"""What load_pack refuses in a pack it did not write itself (edited, tampered, or hostile).

A pack's manifest and sources are read back by `validate PACK` and `inspect`: their strings
end up on a terminal and in reports, their sources in a compiler. So before anything is used
a manifest must be shallow and hold no control characters (a scene name with a newline could
forge a "validation passed" line), and no source may pull in another file (`#include
"/etc/hostname"` would leak that file into the compiler log and the report).
docs/reliability.md lists these limits.
"""
from __future__ import annotations

import re
import unicodedata

MAX_MANIFEST_BYTES = 16 * 1024 * 1024
MAX_PACK_SOURCE_BYTES = 8 * 1024 * 1024     # one source file (generated ones are ~10-100 KB)
MAX_MANIFEST_DEPTH = 32                     # arrays and objects nested (what we write: 5)

# Characters that move the cursor, rewrite a line or reorder text on a terminal
_BAD_CATEGORIES = {"Cc", "Cf", "Zl", "Zp"}


def shown(text: str) -> str:
    """A manifest string for a message: quoted, control characters escaped."""
    return ascii(text) if any(unicodedata.category(c) in _BAD_CATEGORIES for c in text) \
        else repr(text)


def manifest_problem(m) -> str | None:
    """Why this parsed manifest cannot be read further (too deep, a string with control
    characters), or None. Walks without recursion: the depth is what is being checked."""
    stack = [(m, 1, "manifest")]
    while stack:
        value, depth, where = stack.pop()
        if depth > MAX_MANIFEST_DEPTH:
            return f"nested more than {MAX_MANIFEST_DEPTH} deep at {where}"
        if isinstance(value, dict):
            for k, v in value.items():
                stack.append((k, depth, f"{where} key"))
                stack.append((v, depth + 1, f"{where}.{k if _plain(k) else shown(k)}"))
        elif isinstance(value, list):
            stack.extend((v, depth + 1, f"{where}[{i}]") for i, v in enumerate(value))
        elif isinstance(value, str) and not _plain(value):
            return f"{where} holds a control character: {shown(value)}"
    return None


def _plain(text: str) -> bool:
    return not any(unicodedata.category(c) in _BAD_CATEGORIES for c in text)


# A preprocessor directive that reads another file. The preprocessor first joins lines ended
# by a backslash and sees comments as spaces, '%:' and '??=' spell '#' (digraph, trigraph).
_CONTINUATION = re.compile(r"\\\r?\n")
_COMMENT = re.compile(r"/\*.*?\*/|//[^\n]*", re.S)
_READS_FILE = re.compile(r"^[ \t]*(?:#|%:|\?\?=)[ \t]*(include|include_next|import|embed)\b"
                         r"(?![ \t]*<\w+>[ \t]*(?://[^\n]*)?$)", re.M)
# ... except a standard library header by its bare name (the C++ target's <cmath>, <cstdint>):
# a name without '/' or '.' can only be one of the compiler's own headers, nothing of the
# user's machine.


def include_line(source: str) -> tuple[int, str] | None:
    """(line, directive) of the first directive in `source` that would read another file,
    or None. Looked for with comments kept and with comments as spaces (a string holding
    '/*' must not hide a directive; one inside a comment is refused too, which costs
    nothing). The line is counted on the joined text: near enough to say where."""
    joined = _CONTINUATION.sub("", source)
    stripped = _COMMENT.sub(lambda c: " " + "\n" * c.group().count("\n"), joined)
    found = [(t.count("\n", 0, m.start()) + 1, m.group(1))
             for t in (joined, stripped) if (m := _READS_FILE.search(t))]
    return min(found) if found else None
