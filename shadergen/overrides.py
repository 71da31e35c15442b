"""`-D MATERIAL.SLOT.PARAM=VALUE` and `-D PARAM=VALUE`: override a parameter of a scene's
technique uses from the command line (or `api.build_scene(defines=...)`).

VALUE is parsed with the DSL's own value grammar and checked by the DSL checker's own
parameter check (type, range, unit, enum), so a `-D` gives exactly the constant that writing
`PARAM: VALUE` in the .sg file would: the generated sources are the same bytes. Errors are
located on the `-D` argument (file "<command line>") and raise ShadergenError (exit 2).
"""
from __future__ import annotations

import dataclasses
import functools
import re

import lark

from . import ir
from .catalog import Technique, techniques
from .errors import Diagnostic, ExitCode, ShadergenError, Span

SOURCE = "<command line>"
_KEY = re.compile(r"[^\W\d]\w*(?:\.[^\W\d]\w*){2}|[^\W\d]\w*")


@dataclasses.dataclass
class Define:
    """One parsed `-D`: key (PARAM or MATERIAL.SLOT.PARAM), the DSL value, its argument."""

    arg: str
    material: str | None
    slot: str | None
    param: str
    value: object               # dsl.ast.Value

    @property
    def shown(self) -> str:
        return f"-D {self.arg}"


def _error(arg: str, msg: str, col: int = 4, width: int | None = None, hint=None,
           code="E-define") -> ShadergenError:
    shown = f"-D {arg}"
    span = Span(SOURCE, 1, col, 1, col + (width if width else max(1, len(shown) - col + 1)))
    return ShadergenError([Diagnostic(f"{shown}: {msg}", span, hint=hint, code=code)],
                          ExitCode.BAD_INPUT, {SOURCE: shown})


@functools.cache
def _value_parser() -> lark.Lark:
    from .dsl.parser import GRAMMAR
    return lark.Lark(GRAMMAR, parser="lalr", start="value", propagate_positions=True,
                     maybe_placeholders=True, cache=False)


def parse_define(arg: str) -> Define:
    """`KEY=VALUE` -> Define; a located error when the key or the value does not parse."""
    from .dsl.parser import _Build, prescan
    key, eq, text = arg.partition("=")
    if not eq:
        raise _error(arg, "expected KEY=VALUE", hint="e.g. -D f0=0.04 or "
                     "-D face.specular.f0=0.04")
    if not _KEY.fullmatch(key):
        raise _error(arg, f"'{key}' is not PARAM or MATERIAL.SLOT.PARAM", 4, max(1, len(key)),
                     hint="e.g. -D f0=0.04 or -D face.specular.f0=0.04")
    col0 = 4 + len(key) + 1                      # column of VALUE in "-D KEY=VALUE"
    if not text.strip():
        raise _error(arg, "VALUE is empty", col0, 1)
    pad = " " * (col0 - 1)
    try:
        prescan(pad + text, SOURCE)
        tree = _value_parser().parse(pad + text)
    except ShadergenError as e:
        d = e.diagnostics[0]
        raise _error(arg, d.message, d.span.col if d.span else col0, 1, d.hint,
                     d.code or "E-syntax")
    except lark.exceptions.UnexpectedInput as e:
        col = getattr(e, "column", col0) or col0
        raise _error(arg, "VALUE is not a DSL value", col if col >= col0 else col0, 1,
                     hint="write it as in a .sg file: 0.04, 2.2mm, (1, 0.5), #ff8000, name",
                     code="E-syntax")
    value = _Build(SOURCE).value(tree)
    parts = key.split(".")
    return Define(arg, *(parts if len(parts) == 3 else (None, None, parts[0])), value)


def _check(d: Define, t: Technique, cat: dict[str, Technique]) -> ir.ParamValue:
    """The checker's own parameter check, as if `PARAM: VALUE` were written in the use."""
    from .dsl.checker import _Checker
    if d.value.kind in ("uniform", "auto"):
        raise _error(d.arg, f"-D gives a constant; `{d.value.kind}` is written in the .sg file",
                     4 + len(d.arg.partition("=")[0]) + 1, code="E-define")
    c = _Checker(cat)
    p = t.params[d.param]
    pt = c.ptype(p, t.name, d.value.span)
    pv = pt and c.param(p, pt, d.value, t.name, {}, d.value.span)
    errors = [x for x in c.diags if x.severity == "error"]
    if errors or pv is None:
        raise ShadergenError([dataclasses.replace(x, message=f"{d.shown}: {x.message}")
                              for x in errors], ExitCode.BAD_INPUT, {SOURCE: d.shown})
    return pv


def apply_defines(scene: ir.Scene, defines, catalog: dict[str, Technique] | None = None
                  ) -> ir.Scene:
    """A copy of `scene` with every `-D` applied (in order: a later one wins); the scene is
    returned unchanged when there are none."""
    defines = [x if isinstance(x, Define) else parse_define(str(x)) for x in defines or ()]
    if not defines:
        return scene
    cat = techniques() if catalog is None else catalog
    mats = [dataclasses.replace(m, uses=[dataclasses.replace(u, params=dict(u.params))
                                         for u in m.uses]) for m in scene.materials]
    for d in defines:
        if d.material is None:
            hits = [(m, u) for m in mats for u in m.uses
                    if u.technique in cat and d.param in cat[u.technique].params]
            if not hits:
                have = sorted({p for m in mats for u in m.uses if u.technique in cat
                               for p in cat[u.technique].params})
                raise _error(d.arg, f"no technique use of scene '{scene.name}' has a "
                             f"parameter '{d.param}'", 4, len(d.param),
                             hint="parameters: " + (", ".join(have) or "none"))
        else:
            m = next((m for m in mats if m.name == d.material), None)
            if m is None:
                raise _error(d.arg, f"scene '{scene.name}' uses no material '{d.material}'",
                             4, len(d.material), hint="materials: " + (
                                 ", ".join(x.name for x in mats) or "none"))
            u = next((u for u in m.uses if u.slot == d.slot), None)
            if u is None:
                raise _error(d.arg, f"material '{m.name}' has no slot '{d.slot}'",
                             5 + len(d.material), len(d.slot),
                             hint="slots: " + (", ".join(x.slot for x in m.uses) or "none"))
            t = cat[u.technique]
            if d.param not in t.params:
                raise _error(d.arg, f"technique '{t.name}' (slot '{u.slot}' of material "
                             f"'{m.name}') has no parameter '{d.param}'",
                             6 + len(d.material) + len(d.slot), len(d.param),
                             hint="parameters: " + ", ".join(t.params))
            hits = [(m, u)]
        if "camera" in scene.settings and any(
                d.param in cat[u.technique].camera.values() for _, u in hits):
            # one camera for the whole scene: a per-use override would split it
            raise _error(d.arg, f"'{d.param}' carries the camera, which scene '{scene.name}' "
                         f"states in its `camera` setting", 4, len(d.arg.partition("=")[0]),
                         hint="change the scene's camera (docs/dsl.md, \"The camera\")",
                         code="E-define")
        for m, u in hits:
            u.params[d.param] = _check(d, cat[u.technique], cat)
    return dataclasses.replace(scene, materials=mats)
