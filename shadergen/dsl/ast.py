"""Syntax tree of a .sg file.

Every node keeps the Span it came from for diagnostics; spans (and source offsets) are
excluded from equality, so ``parse(fmt(x)) == parse(x)`` compares meaning, not layout.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from ..errors import Span

_NOSPAN = dict(default=None, compare=False, repr=False)


@dataclass
class Value:
    """A literal or reference in argument/setting position.

    kind      value
    number    float; ``unit`` holds an attached unit suffix ("mm", "deg", "%") or ""
    tuple     list[Value] (2 or more: vectors, colours)
    list      list[Value] (``[a, b]``)
    record    list[Field] (``{name: value}``)
    ident     str (enum value, true/false, or a name declared in the material)
    uniform   Value | None (``uniform`` / ``uniform(default)``)
    auto      Value | None (``auto`` / ``auto(budget)``: a quality knob the plan sets)
    string    str (decoded; only ``import`` takes strings, never generated code)
    color     str (``#rrggbb`` / ``#rrggbbaa``, lower case)
    """

    kind: str
    value: object
    unit: str = ""
    span: Span | None = field(**_NOSPAN)
    raw: str | None = field(default=None, compare=False, repr=False)  # a number as written


@dataclass
class Field:
    name: str
    value: Value
    span: Span | None = field(**_NOSPAN)


@dataclass
class Arg:
    name: str
    value: Value
    span: Span | None = field(**_NOSPAN)


@dataclass
class Assign:
    """``slot = technique(arg: value, ...)``"""

    slot: str
    technique: str
    args: list[Arg]
    span: Span | None = field(**_NOSPAN)
    technique_span: Span | None = field(**_NOSPAN)


@dataclass
class Decl:
    """``uniform NAME : TYPE [= value]`` or ``const NAME [: TYPE] = value`` in a material."""

    kind: str                 # "uniform" | "const"
    name: str
    type: str | None
    value: Value | None
    span: Span | None = field(**_NOSPAN)
    type_span: Span | None = field(**_NOSPAN)


@dataclass
class MaterialDecl:
    name: str
    model: str
    body: list                # Assign | Decl, in source order
    span: Span | None = field(**_NOSPAN)
    model_span: Span | None = field(**_NOSPAN)

    @property
    def assigns(self) -> list[Assign]:
        return [s for s in self.body if isinstance(s, Assign)]

    @property
    def decls(self) -> list[Decl]:
        return [s for s in self.body if isinstance(s, Decl)]


@dataclass
class Name:
    name: str
    span: Span | None = field(**_NOSPAN)


@dataclass
class SceneStmt:
    """``use a, b`` / ``targets t, u`` (names), ``output name = material.slot.output`` (the
    four names) or ``setting = value`` (kind "setting")."""

    kind: str                 # "use" | "targets" | "output" | "setting"
    names: list[Name] = field(default_factory=list)
    setting: Arg | None = None
    span: Span | None = field(**_NOSPAN)


@dataclass
class SceneDecl:
    name: str
    body: list[SceneStmt] = field(default_factory=list)
    span: Span | None = field(**_NOSPAN)

    @property
    def uses(self) -> list[tuple[str, Span]]:
        return [(n.name, n.span) for s in self.body if s.kind == "use" for n in s.names]

    @property
    def targets(self) -> list[tuple[str, Span]]:
        return [(n.name, n.span) for s in self.body if s.kind == "targets" for n in s.names]

    @property
    def outputs(self) -> list[list[Name]]:
        """Each ``output`` statement's names: the frame output, material, slot, output."""
        return [s.names for s in self.body if s.kind == "output"]

    @property
    def settings(self) -> list[Arg]:
        return [s.setting for s in self.body if s.kind == "setting"]


@dataclass
class Import:
    path: str
    span: Span | None = field(**_NOSPAN)


@dataclass
class Comment:
    """A comment, kept for the formatter (not part of the program's meaning)."""

    text: str
    line: int
    col: int
    end_line: int
    start_pos: int
    end_pos: int


@dataclass
class Module:
    file: str
    items: list                # Import | MaterialDecl | SceneDecl, in source order
    comments: list[Comment] = field(default_factory=list, compare=False, repr=False)

    @property
    def imports(self) -> list[Import]:
        return [i for i in self.items if isinstance(i, Import)]

    @property
    def materials(self) -> list[MaterialDecl]:
        return [i for i in self.items if isinstance(i, MaterialDecl)]

    @property
    def scenes(self) -> list[SceneDecl]:
        return [i for i in self.items if isinstance(i, SceneDecl)]
