"""Prelude pruning: a program carries only the prelude entries it uses.

A prelude (targets/<t>/prelude.j2, rendered) is cut into entries at brace depth 0: a
`#define` (with its continuation lines), a function definition (through its closing brace),
a `typedef`, a `__constant` declaration, and an `#if`/`#ifdef` ... `#endif` group as one
entry. Each entry defines names (the macro, function, type or constant) and refers to
identifiers (its tokens, comments excluded). The program outside the prelude refers to
identifiers too; an entry is kept when a kept entry or the program refers to one of its
names, transitively: a call graph over the dialect's tokens, not substring matching
(`fetch` in `sg_fetch_x` is not a use). Comment lines go with the entry they precede; the
prelude's leading comment block, preprocessor lines outside groups (`#version`,
`#extension`, `#pragma`), `precision` statements and anything not recognised are kept.

A target opts in with `prune_prelude = true` in target.toml (the GPU targets; the C++
target's prelude is a library its host code calls, so it is whole).
"""
from __future__ import annotations

import functools
import re
from dataclasses import dataclass, field

_IDENT = re.compile(r"[A-Za-z_]\w*")
_COMMENT = re.compile(r"//[^\n]*|/\*.*?\*/", re.S)
_DEFINE = re.compile(r"\s*#\s*define\s+([A-Za-z_]\w*)")
_TYPEDEF = re.compile(r"\s*typedef\b[^;]*?\b([A-Za-z_]\w*)\s*;\s*$")
_CONSTANT = re.compile(r"\s*__constant\b[^=;]*?\b([A-Za-z_]\w*)\s*(=|;)")
_FUNCTION = re.compile(r"\s*(?:(?:inline|static|__inline|const)\s+)*[A-Za-z_]\w*(?:\s*\*)?"
                       r"\s+([A-Za-z_]\w*)\s*\(")
_IF, _ENDIF = re.compile(r"\s*#\s*if"), re.compile(r"\s*#\s*endif\b")
_ELSE = re.compile(r"\s*#\s*(else|elif)\b")


@dataclass
class Entry:
    lines: list[str]
    names: set[str] = field(default_factory=set)     # empty: always kept

    def refs(self) -> set[str]:
        return identifiers("\n".join(self.lines)) - self.names


def identifiers(text: str) -> set[str]:
    """The identifier tokens of C-like text, comments excluded."""
    return set(_IDENT.findall(_COMMENT.sub(" ", text)))


def _depth(line: str) -> int:
    code = _COMMENT.sub(" ", line)
    return code.count("{") - code.count("}")


def entries(prelude: str) -> list[Entry]:
    """The prelude cut into entries (see the module's docstring); their lines, joined with
    newlines, are the prelude again."""
    lines = prelude.split("\n")
    out: list[Entry] = []
    i, pending = 0, []
    while i < len(lines) and lines[i].lstrip().startswith("//"):     # the header: kept
        i += 1
    if i:
        out.append(Entry(lines[:i]))
    while i < len(lines):
        line = lines[i]
        if line.lstrip().startswith("//") or not line.strip():
            pending.append(line)
            i += 1
            continue
        start = i
        names: set[str] = set()
        if _IF.match(line):                               # a conditional group, whole
            depth = 0
            while i < len(lines):
                if _IF.match(lines[i]):
                    depth += 1
                elif _ENDIF.match(lines[i]):
                    depth -= 1
                i += 1
                if depth == 0:
                    break
            inner = entries("\n".join(x for x in lines[start + 1:i - 1]
                                       if not _ELSE.match(x)))
            names = set().union(*(e.names for e in inner)) if inner else set()
            if any(not e.names and any(s.strip() and not s.lstrip().startswith("//")
                                       for s in e.lines) for e in inner):
                names = set()                             # holds something unrecognised
        elif m := _DEFINE.match(line):
            names = {m.group(1)}
            while lines[i].rstrip().endswith("\\") and i + 1 < len(lines):
                i += 1
            i += 1
        elif (m := _TYPEDEF.match(line)) or (m := _CONSTANT.match(line)):
            names = {m.group(1)}
            i += 1
        elif (m := _FUNCTION.match(line)) and ("{" in line or not line.rstrip().endswith(";")):
            names, depth, opened = {m.group(1)}, 0, False
            while i < len(lines):
                depth += _depth(lines[i])
                opened = opened or "{" in _COMMENT.sub(" ", lines[i])
                i += 1
                if opened and depth <= 0:
                    break
        else:
            i += 1                                        # not recognised: kept
        out.append(Entry(pending + lines[start:i], names))
        pending = []
    if pending:
        out.append(Entry(pending))
    return out


@functools.lru_cache(maxsize=64)
def _graph(prelude: str):
    """The prelude's entries, each one's references, where each name is defined, and what
    is always kept (a few preludes, rendered once per target and stage: computed once)."""
    parts = entries(prelude)
    refs = [frozenset(e.refs()) for e in parts]
    defines: dict[str, tuple[int, ...]] = {}
    for k, e in enumerate(parts):
        for n in e.names:
            defines[n] = defines.get(n, ()) + (k,)
    return parts, refs, defines, frozenset(k for k, e in enumerate(parts) if not e.names)


def prune(prelude: str, program: str) -> str:
    """The prelude less every entry that nothing in `program` (the rest of the source)
    uses, directly or through the entries it keeps."""
    parts, refs, defines, always = _graph(prelude)
    keep, seen = set(always), set()
    todo = [n for n in identifiers(program) if n in defines]
    todo += [r for k in always for r in refs[k]]
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        for k in defines.get(name, ()):
            if k not in keep:
                keep.add(k)
                todo.extend(refs[k])
    return "\n".join(line for k, e in enumerate(parts) if k in keep for line in e.lines)
