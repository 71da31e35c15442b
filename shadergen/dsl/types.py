"""Parameter types: the type expressions of technique.toml and how DSL values convert to them.

A ``[params.X] type = "..."`` string is one of (docs/dsl.md "Parameter types"):

    float  int  bool  vec2  vec3  vec4  color       scalars and vectors (may be uniforms)
    enum(a, b, c)                                  one identifier of a closed set
    list<T>  list<T, N>  list<T, A..B>             a list (any / exactly N / A to B items)
    {name: T, other: T}                            a record; every field is required

``range`` and ``unit`` of the declaration apply to every number inside the value.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

from ..catalog import PARAM_COMPONENTS
from . import units
from .ast import Value

MAX_LIST = 4096


@dataclass(frozen=True)
class Type:
    kind: str                                # scalar | vector | enum | list | record
    name: str = ""                           # scalar/vector: float int bool vecN color
    size: int = 1                            # vector components
    values: tuple[str, ...] = ()             # enum
    elem: "Type | None" = None               # list
    min_len: int = 0
    max_len: int = MAX_LIST
    fields: tuple[tuple[str, "Type"], ...] = field(default=())   # record, declared order

    @property
    def uniformable(self) -> bool:
        """Only scalars and vectors exist as uniforms / kernel arguments in every target."""
        return self.kind in ("scalar", "vector")

    def __str__(self) -> str:
        if self.kind in ("scalar", "vector"):
            return self.name
        if self.kind == "enum":
            return "enum(" + ", ".join(self.values) + ")"
        if self.kind == "list":
            n = "" if (self.min_len, self.max_len) == (0, MAX_LIST) else \
                f", {self.min_len}" if self.min_len == self.max_len else \
                f", {self.min_len}..{self.max_len}"
            return f"list<{self.elem}{n}>"
        return "{" + ", ".join(f"{k}: {t}" for k, t in self.fields) + "}"


_TOKEN = re.compile(r"\s*(\.\.|[A-Za-z_]\w*|\d+|[<>(){},:])")


def parse_type(text: str) -> Type:
    """Parse a type expression; ValueError (with the reason) if it is not one."""
    toks, pos = [], 0
    text = text.strip()
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if not m:
            raise ValueError(f"bad type {text!r} at {text[pos:]!r}")
        toks.append(m.group(1))
        pos = m.end()
    toks.append("")
    i = 0

    def take(want: str | None = None) -> str:
        nonlocal i
        tok = toks[i]
        if want is not None and tok != want:
            raise ValueError(f"bad type {text!r}: expected {want!r}, found {tok or 'end'!r}")
        i += 1
        return tok

    def one() -> Type:
        tok = take()
        if tok in PARAM_COMPONENTS:
            n = PARAM_COMPONENTS[tok]
            return Type("scalar" if tok in ("float", "int", "bool") else "vector", tok, n)
        if tok == "enum":
            take("(")
            vals = [take()]
            while toks[i] == ",":
                take(",")
                vals.append(take())
            take(")")
            if not all(re.fullmatch(r"[A-Za-z_]\w*", v) for v in vals) or len(set(vals)) < len(vals):
                raise ValueError(f"bad type {text!r}: enum values are distinct identifiers")
            return Type("enum", values=tuple(vals))
        if tok == "list":
            take("<")
            elem = one()
            lo, hi = 0, MAX_LIST
            if toks[i] == ",":
                take(",")
                lo = hi = int(take())
                if toks[i] == "..":
                    take("..")
                    hi = int(take())
            take(">")
            if not 0 <= lo <= hi <= MAX_LIST:
                raise ValueError(f"bad type {text!r}: list length bounds")
            return Type("list", elem=elem, min_len=lo, max_len=hi)
        if tok == "{":
            fields = []
            while toks[i] != "}":
                name = take()
                take(":")
                fields.append((name, one()))
                if toks[i] == ",":
                    take(",")
            take("}")
            if not fields or len({f for f, _ in fields}) < len(fields):
                raise ValueError(f"bad type {text!r}: a record has distinct fields")
            return Type("record", fields=tuple(fields))
        raise ValueError(f"bad type {text!r}: unknown type {tok!r}")

    t = one()
    if toks[i] != "":
        raise ValueError(f"bad type {text!r}: unexpected {toks[i]!r}")
    return t


def srgb_to_linear(c: float) -> float:
    """IEC 61966-2-1 sRGB transfer function, inverted (hex colours are sRGB-encoded)."""
    return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4


_SHAPE = {"float": "a number", "int": "an integer", "bool": "true or false"}


def a(t) -> str:
    """'a float', 'an int', 'an enum(...)'."""
    s = str(t)
    return ("an " if s[:1] in "aeiou" else "a ") + s


def example(t: Type) -> str:
    if t.kind == "scalar":
        return {"float": "0.5", "int": "3", "bool": "true"}[t.name]
    if t.kind == "vector":
        return "(" + ", ".join(["0.0"] * t.size) + ")" + (" or #rrggbb" if t.name == "color" else "")
    if t.kind == "enum":
        return t.values[0]
    if t.kind == "list":
        return f"[{example(t.elem)}]"
    return "{" + ", ".join(f"{k}: {example(ft)}" for k, ft in t.fields) + "}"


def describe(v: Value) -> str:
    return {"number": "a number", "tuple": f"a tuple of {len(v.value) if isinstance(v.value, list) else 0}",
            "list": "a list", "record": "a record", "ident": f"'{v.value}'", "uniform": "uniform",
            "string": "a string", "color": "a colour"}.get(v.kind, v.kind)


class Converter:
    """Convert one DSL value to a declared type, reporting every problem through ``error``.

    ``what`` names the value in messages ("parameter 'f0' of skin_x"); ``rng``/``unit`` are
    the declaration's, applied to every number inside (``unit=None``: any known unit, not
    converted yet). Returns None after an error.
    """

    def __init__(self, error, what: str, rng=None, unit: str | None = "", suggest=None):
        self.error, self.what, self.rng, self.unit = error, what, rng, unit
        self.suggest = suggest or (lambda name, options: None)

    def __call__(self, v: Value, t: Type, where: str = ""):
        label = self.what + where
        if v.kind == "string":
            self.error(f"{label} is {a(t)}: a string is never a parameter value", v.span,
                       hint="strings are only for `import`; they never reach generated code",
                       code="E-type")
            return None
        if v.kind == "uniform":
            self.error(f"{label}: `uniform` may only be the whole value of a parameter", v.span,
                       code="E-not-uniform")
            return None
        if v.kind == "auto":
            self.error(f"{label}: `auto` may only be the whole value of a quality knob",
                       v.span, code="E-auto")
            return None
        if t.kind == "scalar":
            return self.scalar(v, t, label)
        if t.kind == "vector":
            return self.vector(v, t, label)
        if t.kind == "enum":
            if v.kind != "ident" or v.value not in t.values:
                got = f"'{v.value}'" if v.kind == "ident" else describe(v)
                self.error(f"{label} is one of {', '.join(t.values)}; got {got}", v.span,
                           hint=self.suggest(v.value, t.values) if v.kind == "ident" else None,
                           code="E-enum")
                return None
            return v.value
        if t.kind == "list":
            if v.kind != "list":
                self.error(f"{label} is {a(t)}: expected a list like {example(t)}", v.span,
                           code="E-type")
                return None
            if not t.min_len <= len(v.value) <= t.max_len:
                want = str(t.min_len) if t.min_len == t.max_len else f"{t.min_len} to {t.max_len}"
                self.error(f"{label} has {len(v.value)} item(s); it takes {want}", v.span,
                           code="E-length")
                return None
            out = [self(x, t.elem, f"{where}[{k}]") for k, x in enumerate(v.value)]
            return None if any(x is None for x in out) else out
        return self.record(v, t, where, label)

    def record(self, v: Value, t: Type, where: str, label: str):
        if v.kind != "record":
            self.error(f"{label} is a record: expected {example(t)}", v.span, code="E-type")
            return None
        decl, seen, out, ok = dict(t.fields), {}, {}, True
        for f in v.value:
            if f.name not in decl:
                self.error(f"{label} has no field '{f.name}'", f.span,
                           hint=self.suggest(f.name, decl) or "fields: " + ", ".join(decl),
                           code="E-unknown-field")
                ok = False
            elif f.name in seen:
                self.error(f"field '{f.name}' given twice", f.span, code="E-duplicate")
                ok = False
            else:
                seen[f.name] = f
        missing = [k for k in decl if k not in seen]
        if missing:
            self.error(f"{label} is missing field(s) {', '.join(missing)}", v.span,
                       hint=f"write e.g. {example(t)}", code="E-missing-field")
            ok = False
        for k, ft in t.fields:
            if k in seen:
                out[k] = self(seen[k].value, ft, f"{where}.{k}")
                ok = ok and out[k] is not None
        return out if ok else None

    def number(self, v: Value, label: str, integer: bool):
        if self.unit is None:                 # a declaration: units are checked where used
            x, why = v.value, (f"unknown unit '{v.unit}'" if v.unit and v.unit not in
                               units.UNITS else None)
        else:
            x, why = units.convert(v.value, v.unit, self.unit)
        if why:
            self.error(f"{label}: {why}", v.span,
                       hint=f"its unit is '{self.unit}'" if self.unit else
                       "write a plain number", code="E-unit")
            return None
        if not math.isfinite(x):
            self.error(f"{label}: {v.value!r} is not a finite number", v.span, code="E-range")
            return None
        if integer and x != int(x):
            self.error(f"{label} is an int, got {x:g}", v.span, code="E-type")
            return None
        if self.rng:
            lo, hi = self.rng
            if not lo <= x <= hi:
                u = units.describe(self.unit)
                shown = f"{x:g}{u}" + (f" ({v.value:g}{v.unit})" if v.unit and v.unit != self.unit else "")
                self.error(f"{label} is out of range: {shown}", v.span,
                           hint=f"allowed range is [{lo:g}, {hi:g}]{u}", code="E-range")
                return None
        return int(x) if integer else x

    def scalar(self, v: Value, t: Type, label: str):
        if t.name == "bool":
            if v.kind != "ident" or v.value not in ("true", "false"):
                self.error(f"{label} is a bool: expected true or false, got {describe(v)}",
                           v.span, code="E-type")
                return None
            return v.value == "true"
        if v.kind != "number":
            self.error(f"{label} is {a(t.name)}: expected {_SHAPE[t.name]}, got {describe(v)}",
                       v.span, hint=f"e.g. {example(t)}", code="E-type")
            return None
        return self.number(v, label, t.name == "int")

    def vector(self, v: Value, t: Type, label: str):
        if v.kind == "color" and t.name == "color":
            digits = v.value[1:]
            if len(digits) != 6 or not re.fullmatch(r"[0-9a-f]+", digits):
                self.error(f"{label}: '{v.value}' is not a colour", v.span,
                           hint="write #rrggbb (sRGB, hex digits)", code="E-type")
                return None
            comps = [Value("number", srgb_to_linear(int(digits[k:k + 2], 16) / 255.0), span=v.span)
                     for k in (0, 2, 4)]
        elif v.kind == "tuple" and len(v.value) == t.size:
            comps = v.value
        else:
            self.error(f"{label} is {a(t.name)}: expected a tuple of {t.size} numbers, got "
                       f"{describe(v)}", v.span, hint=f"e.g. {example(t)}", code="E-type")
            return None
        out = []
        for c in comps:
            if c.kind != "number":
                self.error(f"{label}: components are numbers, got {describe(c)}", c.span,
                           code="E-type")
                return None
            out.append(self.number(c, label, False))
        return None if any(x is None for x in out) else out
