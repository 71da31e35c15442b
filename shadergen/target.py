"""A code-generation target: one folder under targets/ (target.toml, prelude.j2, entry.j2).

Everything that differs between shading languages lives in that folder: type names, literal
spelling, the prelude that maps the technique dialect's names, and the entry-point wrapper.
This class only reads the folder; it knows no language by name.
"""
from __future__ import annotations

import functools
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .catalog import tomllib
from .resources import subfolders, targets_root

# Group 1 is a comment (left alone by both rewrites); group 2 what the rewrite is about.
_COMMENT = r"(//[^\n]*|/\*.*?\*/)"
# A decimal floating literal not suffixed nor inside an identifier.
_FLOAT_LITERAL = re.compile(
    _COMMENT + r"|(?<![\w.])((?:\d+\.\d*|\.\d+)(?:[eE][+-]?\d+)?|\d+[eE][+-]?\d+)(?![\w.])",
    re.S)
# A function call's name.
_CALL = re.compile(_COMMENT + r"|\b([A-Za-z_]\w*)(?=\s*\()", re.S)


def _matching_paren(source: str, open_: int) -> int:
    """Index of the ')' closing the '(' at `open_`."""
    depth = 0
    for i in range(open_, len(source)):
        depth += {"(": 1, ")": -1}.get(source[i], 0)
        if depth == 0:
            return i
    raise ValueError(f"unbalanced parenthesis at offset {open_}")


def format_float(x: float) -> str:
    """Shortest decimal that round-trips through float32, always with a '.' (so it is float)."""
    s = np.format_float_positional(np.float32(x), unique=True, trim="0")
    if "e" not in s and "." not in s:
        s += ".0"
    return s if not s.endswith(".") else s + "0"


@dataclass(frozen=True)
class Target:
    name: str
    language: str
    stage: str
    file_ext: str
    float_suffix: str
    types: dict[str, str]
    rename: dict[str, str]       # dialect function name -> this target's (prelude) name
    runner: str
    folder: Path
    options: dict

    @property
    def prelude_path(self) -> Path:
        return self.folder / "prelude.j2"

    @property
    def entry_path(self) -> Path:
        return self.entry_path_for(None)

    @property
    def stages(self) -> list[str]:
        """Entry-point stages this target can wrap a body in (its default stage first)."""
        return [self.stage] + sorted(s for s in self.options.get("entries", {})
                                     if s != self.stage)

    def stage_for(self, wanted: str | None) -> str:
        """The stage a technique declared as `wanted` ("comp", or "" for none) runs as here:
        that stage where this target has an entry point for it, else the default stage."""
        return wanted if wanted in self.stages else self.stage

    def entry_path_for(self, stage: str | None) -> Path:
        """The entry wrapper of `stage` (target.toml [entries]; default stage: entry.j2)."""
        if stage in (None, self.stage):
            return self.folder / "entry.j2"
        entries = self.options.get("entries", {})
        if stage not in entries:
            raise KeyError(f"target {self.name} has no {stage!r} entry point "
                           f"(stages: {', '.join(self.stages)})")
        return self.folder / entries[stage]

    def literal(self, value, type_: str) -> str:
        """A constant folded into source, spelled in the technique dialect (pre-suffixing)."""
        if type_ == "bool":
            return "true" if value else "false"
        if type_ == "int":
            return str(int(value))
        if type_ == "float":
            return format_float(value)
        if type_ in ("vec2", "vec3", "vec4", "color") and len(value) in (2, 3, 4):
            return f"vec{len(value)}({', '.join(format_float(v) for v in value)})"
        # enum / list / record parameters drive the template (Jinja), they have no spelling
        raise ValueError(f"a {type_} parameter cannot be folded into {self.name} source; "
                         f"the template must use it at generation time")

    def const_array(self, elem_type: str, name: str, values: list[str]) -> str:
        """A function-scope constant array, `values` already spelled in the dialect."""
        n = len(values)
        init = self.options["array_init"].format(type=elem_type, n=n, values=", ".join(values))
        return f"const {elem_type} {name}[{n}] = {init};"

    def rename_calls(self, body: str) -> str:
        """Dialect calls whose name the target uses otherwise (e.g. OpenCL's own fract)."""
        if not self.rename:
            return body
        return _CALL.sub(lambda m: m.group(1) or self.rename.get(m.group(2), m.group(2)), body)

    def construct_calls(self, source: str) -> str:
        """Constructor calls spelled as casts (target.toml [construct]): `vec3(a, f(b))`
        becomes `((float3)(a, f(b)))`, so no variadic macro is needed to spell them."""
        table = self.options.get("construct")
        if not table:
            return source
        out, pos = [], 0
        for m in _CALL.finditer(source):
            if m.group(1) or m.group(2) not in table or m.start() < pos:
                continue
            open_ = source.index("(", m.end())
            close = _matching_paren(source, open_)
            out.append(source[pos:m.start()])
            out.append(f"(({table[m.group(2)]})"
                       f"{self.construct_calls(source[open_:close + 1])})")
            pos = close + 1
        out.append(source[pos:])
        return "".join(out)

    def finish(self, source: str) -> str:
        """Target-wide rewrites of rendered source (constructors, float literal suffixes)."""
        source = self.construct_calls(source)
        if self.float_suffix:
            source = _FLOAT_LITERAL.sub(
                lambda m: m.group(1) or m.group(2) + self.float_suffix, source)
        return source


@functools.cache
def targets() -> dict[str, Target]:
    found = {}
    for folder in subfolders(targets_root()):
        if not (folder / "target.toml").is_file():
            continue
        data = tomllib.loads((folder / "target.toml").read_text(encoding="utf-8"))
        known = {"name", "language", "stage", "file_ext", "float_suffix", "types", "rename",
                 "runner"}
        found[data["name"]] = Target(
            name=data["name"], language=data["language"], stage=data["stage"],
            file_ext=data["file_ext"], float_suffix=data.get("float_suffix", ""),
            types=data["types"], rename=data.get("rename", {}), runner=data["runner"],
            folder=folder,
            options={k: v for k, v in data.items() if k not in known})
    return found
