"""Which names a user may give (materials, scenes, material uniforms and constants).

A name reaches generated code (uniforms) and the manifest a host reads, so it
must be an identifier in every target and must not be a reserved word of any. Each target
declares its words in one place, targets/<t>/target.toml: ``reserved = [...]`` (its
language's keywords and words reserved for future use) and ``reserved_patterns`` (the rules
such as GLSL's ``gl_`` prefix or C's ``__``), each with the specification section it comes
from. A derived target (``inherit``) has its parent's words and patterns plus its own.
"""
from __future__ import annotations

import functools
import re

from ..target import targets

MAX_NAME = 63          # C99 5.2.4.1: 63 significant initial characters in an identifier
DSL_KEYWORDS = frozenset({"material", "scene", "use", "targets", "output", "uniform", "const",
                          "import", "true", "false", "auto"})
# shadergen's own namespace in generated code: entry points sg_*, uniforms u_*
OWN = [(re.compile(r"sg_"), "names starting sg_ are shadergen's generated names"),
       (re.compile(r"u_"), "names starting u_ are shadergen's uniform names")]


@functools.cache
def reserved_words() -> dict[str, frozenset[str]]:
    """Target name -> its reserved words (target.toml ``reserved``, inheritance resolved)."""
    return {name: frozenset(t.options.get("reserved", []))
            for name, t in sorted(targets().items())}


@functools.cache
def reserved_patterns() -> dict[str, list[tuple[re.Pattern, str]]]:
    """Target name -> (regex matched at the name's start, why) from ``reserved_patterns``."""
    return {name: [(re.compile(p["regex"]), p["why"])
                   for p in t.options.get("reserved_patterns", [])]
            for name, t in sorted(targets().items())}


def name_problem(name: str) -> tuple[str, str | None] | None:
    """Why ``name`` cannot be a user name in every target, with a hint; None if it can."""
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name):
        return (f"'{name}' is not a valid identifier in every target",
                "names use ASCII letters, digits and _, and do not start with a digit")
    if len(name) > MAX_NAME:
        return f"name is {len(name)} characters long; the limit is {MAX_NAME}", None
    if name in DSL_KEYWORDS:
        return f"'{name}' is a keyword of the material language", "choose another name"
    for rx, why in OWN:
        if rx.match(name):
            return f"'{name}' is reserved: {why}", "choose another name"
    patterns = reserved_patterns()
    for target, words in reserved_words().items():
        if name in words:
            return (f"'{name}' is a reserved word in target {target}",
                    f"it would collide in generated {target} code; e.g. '{name}_'"
                    if not name.endswith("_") else "choose another name")
        for rx, why in patterns[target]:
            if rx.match(name):
                return f"'{name}' is reserved in target {target}: {why}", "choose another name"
    return None
