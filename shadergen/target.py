"""A code-generation target: one folder under targets/ (target.toml, templates, Python).

Everything that differs between shading languages lives in that folder: type names, literal
spelling, the prelude that maps the technique dialect's names, the entry-point wrappers, the
runner that executes its sources (runner.py), its strict checker (strict.py), its reserved
words and its precision bounds (precision.py). This module only reads the folders; it knows
no language by name.

A target may derive from another (MaterialX's `<targetdef name="genmsl" inherit="genglsl"/>`):
`inherit = "glsl"` in target.toml puts the parent's declaration under the child's (tables
merged key by key, the child's keys winning; lists replaced, except the reserved words and
patterns, which add up along the chain), and every template or Python file the child's folder
lacks is taken from the nearest ancestor's folder. A derived target holds only what differs.
"""
from __future__ import annotations

import copy
import functools
import re
from dataclasses import dataclass
from pathlib import Path


from .catalog import tomllib
from .resources import subfolders, targets_root

# Group 1 is a comment (left alone by both rewrites); group 2 what the rewrite is about.
_COMMENT = r"(//[^\n]*|/\*.*?\*/)"
# A decimal floating literal not suffixed nor inside an identifier.
_FLOAT_LITERAL = re.compile(
    _COMMENT + r"|(?<![\w.])((?:\d+\.\d*|\.\d+)(?:[eE][+-]?\d+)?|\d+[eE][+-]?\d+)(?![\w.])",
    re.S)
_COMMENT_AT = re.compile(r"//[^\n]*|/\*.*?\*/", re.S)
# A swizzle after a value (name, call or index): `.xy`, `.rgb`, `.a` (not a call already).
_SWIZZLE = re.compile(_COMMENT + r"|(?<=[\w)\]])\.([xyzw]{1,4}|[rgba]{1,4})\b(?!\s*\()", re.S)
_RGBA = str.maketrans("rgba", "xyzw")
# A function call's name.
_CALL = re.compile(_COMMENT + r"|\b([A-Za-z_]\w*)(?=\s*\()", re.S)


def _matching_paren(source: str, open_: int) -> int:
    """Index of the ')' closing the '(' at `open_`, parentheses in comments not counted."""
    depth, i = 0, open_
    while i < len(source):
        m = _COMMENT_AT.match(source, i)
        if m:
            i = m.end()
            continue
        depth += {"(": 1, ")": -1}.get(source[i], 0)
        if depth == 0:
            return i
        i += 1
    raise ValueError(f"unbalanced parenthesis at offset {open_}")


def format_float(x: float) -> str:
    """Shortest decimal that round-trips through float32, always with a '.' (so it is float)."""
    import numpy as np      # here, not at the top: a no-op build spells no literal
    s = np.format_float_positional(np.float32(x), unique=True, trim="0")
    if "e" not in s and "." not in s:
        s += ".0"
    return s if not s.endswith(".") else s + "0"


# Looked up for every variant of every build (the manifest's interface and support files):
# once a process. Target folders do not change under a running build.
@functools.lru_cache(maxsize=4096)
def _lookup(lineage: tuple[Path, ...], folder: Path, name: str) -> Path:
    for f in lineage:
        if (f / name).is_file():
            return f / name
    return folder / name


@functools.lru_cache(maxsize=64)
def _text(path: Path) -> str:
    return path.read_text(encoding="utf-8")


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
    inherit: str | None = None    # the parent target's name (target.toml `inherit`)
    folders: tuple[Path, ...] = ()   # where its files are looked up: own folder, then ancestors'

    @property
    def lineage(self) -> tuple[Path, ...]:
        return self.folders or (self.folder,)

    def file(self, name: str) -> Path:
        """`name` from this target's folder, else from the nearest ancestor's folder that holds
        it (a derived target holds only the files that differ); this folder's path if none."""
        return _lookup(self.lineage, self.folder, name)

    def module(self, name: str) -> str | None:
        """The import name of the Python file `name`.py this target uses (its own or the
        nearest ancestor's: e.g. glsl_es's strict checker is glsl's), or None if none has it."""
        path = self.file(f"{name}.py")
        return f"shadergen.targets.{path.parent.name}.{name}" if path.is_file() else None

    @property
    def vertex_program(self) -> tuple[str, str] | None:
        """(path in the pack, source) of the full-screen vertex program its fragment passes
        are drawn with (target.toml [vertex]), or None for a target without one."""
        v = self.options.get("vertex")
        return (v["pack"], _text(self.file(v["file"]))) if v else None

    @property
    def prelude_path(self) -> Path:
        return self.file("prelude.j2")

    @property
    def entry_path(self) -> Path:
        return self.entry_path_for(None)

    @property
    def stages(self) -> list[str]:
        """Entry-point stages this target can wrap a body in (its default stage first)."""
        # no_stages: entries inherited from a parent that this target cannot run (Vulkan's
        # vertex programs: docs/geometry.md)
        skip = set(self.options.get("no_stages", ()))
        return [self.stage] + sorted(s for s in self.options.get("entries", {})
                                     if s != self.stage and s not in skip)

    def stage_for(self, wanted: str | None) -> str:
        """The stage a technique declared as `wanted` ("comp", or "" for none) runs as here:
        that stage where this target has an entry point for it, else the default stage."""
        return wanted if wanted in self.stages else self.stage

    def entry_path_for(self, stage: str | None) -> Path:
        """The entry wrapper of `stage` (target.toml [entries]; default stage: entry.j2)."""
        if stage in (None, self.stage):
            return self.file("entry.j2")
        entries = self.options.get("entries", {})
        if stage not in entries:
            raise KeyError(f"target {self.name} has no {stage!r} entry point "
                           f"(stages: {', '.join(self.stages)})")
        return self.file(entries[stage])

    def emits(self, technique: str) -> bool:
        """Whether this target emits `technique` (target.toml `techniques`, the list of
        those it has a form of; absent: every technique). A scene asking for a technique the
        target lacks gets no variant of it there (plan.make_plan notes it)."""
        only = self.options.get("techniques")
        if only is not None and technique not in only:
            return False
        # a vertex program needs a vertex entry point: a target without one has no form of it
        from .catalog import techniques
        t = techniques().get(technique)
        return t is None or t.stage != "vert" or "vert" in self.stages

    def file_ext_for(self, stage: str) -> str:
        """The pack file extension of a program of `stage` (target.toml [file_exts]; default
        file_ext): a vertex program is a .vert where GL tells stages by extension."""
        return self.options.get("file_exts", {}).get(stage, self.file_ext)

    def literal(self, value, type_: str) -> str:
        """A constant folded into source, spelled in the technique dialect (pre-suffixing).
        A negative number is parenthesized: templates write `-{{ p.x }}` or `a-{{ p.x }}`,
        and `--0.0` would be a decrement, not a number (-0 is a value the checker accepts)."""
        if type_ == "bool":
            return "true" if value else "false"
        if type_ in ("int", "float"):
            text = str(int(value)) if type_ == "int" else format_float(value)
            return f"({text})" if text.startswith("-") else text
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

    def swizzle_calls(self, source: str) -> str:
        """Swizzles as member calls (target.toml `swizzle_call = true`, for a language whose
        vectors are classes: C++): `v.xy` -> `v.xy()`, `c.rgb` -> `c.xyz()`, `c.a` -> `c.w`
        (one component of x, y, z, w stays a data member)."""
        if not self.options.get("swizzle_call"):
            return source

        def one(m):
            if m.group(1):
                return m.group(1)
            s = m.group(2).translate(_RGBA)
            return f".{s}" if len(s) == 1 else f".{s}()"
        return _SWIZZLE.sub(one, source)

    def finish(self, source: str) -> str:
        """Target-wide rewrites of rendered source (constructors, swizzles, float literal
        suffixes)."""
        source = self.swizzle_calls(self.construct_calls(source))
        if self.float_suffix:
            source = _FLOAT_LITERAL.sub(
                lambda m: m.group(1) or m.group(2) + self.float_suffix, source)
        return source


# Lists that a derived target extends instead of replacing (its additions only).
ADDITIVE = ("reserved", "reserved_patterns")
# Keys that describe one folder and are never inherited.
OWN = ("name", "inherit")


def merge(parent: dict, child: dict) -> dict:
    """The child's declaration over its parent's: tables merged key by key (the child's keys
    win), lists and values replaced, except ADDITIVE lists (the parent's, then the child's)."""
    out = {k: v for k, v in parent.items() if k not in OWN}
    for k, v in child.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = merge(out[k], v)
        elif k in ADDITIVE and isinstance(out.get(k), list):
            out[k] = out[k] + [x for x in v if x not in out[k]]
        else:
            out[k] = v
    return out


def _declarations() -> dict[str, tuple[Path, dict]]:
    """Target name -> (its folder, its target.toml as written)."""
    found = {}
    for folder in subfolders(targets_root()):
        if (folder / "target.toml").is_file():
            data = tomllib.loads((folder / "target.toml").read_text(encoding="utf-8"))
            found[data["name"]] = (folder, data)
    return found


def _resolve(name: str, declared: dict, chain: tuple[str, ...] = ()) -> tuple[dict, tuple]:
    """(the merged declaration of `name`, the folders of its lineage, own first)."""
    if name in chain:
        raise ValueError(f"targets inherit in a cycle: {' -> '.join(chain + (name,))}")
    folder, data = declared[name]
    parent = data.get("inherit")
    if parent is None:
        return copy.deepcopy(data), (folder,)
    if parent not in declared:
        raise ValueError(f"target {name} inherits {parent!r}, which no targets/*/target.toml "
                         f"declares")
    base, folders = _resolve(parent, declared, chain + (name,))
    return merge(base, copy.deepcopy(data)), (folder,) + folders


@functools.cache
def targets() -> dict[str, Target]:
    """Every target folder under targets/, inheritance resolved."""
    declared = _declarations()
    found = {}
    for name in declared:
        data, folders = _resolve(name, declared)
        known = {"name", "language", "stage", "file_ext", "float_suffix", "types", "rename",
                 "runner", "inherit"}
        found[name] = Target(
            name=name, language=data["language"], stage=data["stage"],
            file_ext=data["file_ext"], float_suffix=data.get("float_suffix", ""),
            types=data["types"], rename=data.get("rename", {}), runner=data["runner"],
            folder=folders[0], inherit=declared[name][1].get("inherit"), folders=folders,
            options={k: v for k, v in data.items() if k not in known})
    return found


def checked_targets(names) -> list[str] | None:
    """--target values checked against the target folders (an unknown one is the user's
    error, exit 2); None when none was given (every target of the scene)."""
    from .errors import fail
    names = [names] if isinstance(names, str) else list(names or ())
    for t in names:
        if t not in targets():
            raise fail(f"--target {t}: unknown target", hint="targets: " + ", ".join(targets()))
    return names or None
