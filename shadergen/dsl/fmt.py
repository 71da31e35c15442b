"""The canonical formatter behind ``shadergen fmt``.

The layout is a function of the syntax tree alone (plus where comments sit), so formatting is
idempotent and ``parse(format_source(x)) == parse(x)``. Comments are kept: one before a
statement stays before it, one after a statement on its last line stays after it, one inside
a statement moves before that statement. Two-space indents; an assignment longer than WIDTH
puts one argument per line; long ``use``/``targets`` lists wrap.
"""
from __future__ import annotations

import math
import re

from . import ast
from .parser import parse

WIDTH = 100
IND = "  "
_GAP = re.compile(r"\s*")


def format_number(x: float) -> str:
    if math.isinf(x):
        return "-1e999" if x < 0 else "1e999"
    if x == 0 and math.copysign(1.0, x) < 0:
        return "-0.0"
    if x.is_integer() and abs(x) < 1e16:
        return str(int(x))
    s = repr(x)
    if "e" in s:
        mant, exp = s.split("e")
        s = f"{mant}e{int(exp)}"
    return s


def format_string(s: str) -> str:
    out = []
    for ch in s:
        if ch in '"\\':
            out.append("\\" + ch)
        elif ch == "\n":
            out.append("\\n")
        elif ch == "\t":
            out.append("\\t")
        elif not ch.isprintable() and ord(ch) < 0x10000:
            out.append(f"\\u{ord(ch):04x}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def format_value(v: ast.Value) -> str:
    k = v.kind
    if k == "number":             # spelled as written (1.0 stays 1.0), else shortest form
        raw = v.raw.lower().lstrip("+") if v.raw else None
        return (raw if raw and float(raw) == v.value else format_number(v.value)) + v.unit
    if k == "tuple":
        return "(" + ", ".join(format_value(x) for x in v.value) + ")"
    if k == "list":
        return "[" + ", ".join(format_value(x) for x in v.value) + "]"
    if k == "record":
        return "{" + ", ".join(f"{f.name}: {format_value(f.value)}" for f in v.value) + "}"
    if k == "uniform":
        return "uniform" if v.value is None else f"uniform({format_value(v.value)})"
    if k == "auto":
        return "auto" if v.value is None else f"auto({format_value(v.value)})"
    if k == "string":
        return format_string(v.value)
    return str(v.value)        # ident, color (already lower case)


def _start(span) -> tuple[int, int]:
    return (span.line, span.col)


def _end(span) -> tuple[int, int]:
    return (span.end_line or span.line, span.end_col or span.col)


class _Formatter:
    def __init__(self, mod: ast.Module, text: str):
        self.text = text
        self.all = sorted(mod.comments, key=lambda c: (c.line, c.col))
        self.next = 0                   # self.all[self.next:] are not emitted yet
        self.out: list[str] = []
        self.mod = mod

    # -- comments -------------------------------------------------------------------------
    def before(self, pos: tuple[int, int]) -> list[ast.Comment]:
        """Take the comments that start before `pos`."""
        start = self.next
        while self.next < len(self.all) and \
                (self.all[self.next].line, self.all[self.next].col) < pos:
            self.next += 1
        return self.all[start:self.next]

    def trailing(self, line: int, limit: tuple[int, int] | None) -> str:
        """Take the comments on `line` (before `limit`), as text to append to that line."""
        start = self.next
        while self.next < len(self.all) and self.all[self.next].line == line and (
                limit is None or (self.all[self.next].line, self.all[self.next].col) < limit):
            self.next += 1
        return "".join(" " + self._text(c) for c in self.all[start:self.next])

    def _text(self, c: ast.Comment) -> str:
        return c.text.replace("\r\n", "\n")

    def blank(self) -> None:
        if self.out and self.out[-1] != "":
            self.out.append("")

    def comments(self, cs: list[ast.Comment], indent: str) -> None:
        for c in cs:
            self.out.append(indent + self._text(c))
            if _GAP.match(self.text, c.end_pos).group().count("\n") >= 2:
                self.blank()

    # -- layout ---------------------------------------------------------------------------
    def run(self) -> str:
        items = self.mod.items
        for i, item in enumerate(items):
            nxt = _start(items[i + 1].span) if i + 1 < len(items) else None
            if i and not (isinstance(item, ast.Import) and isinstance(items[i - 1], ast.Import)):
                self.blank()
            self.comments(self.before(_start(item.span)), "")
            if isinstance(item, ast.Import):
                self.stmt([f"import {format_string(item.path)}"], item.span, nxt, "")
            else:
                self.block(item, nxt)
        rest = self.all[self.next:]
        if rest:
            self.blank()
            self.comments(rest, "")
        while self.out and self.out[-1] == "":
            self.out.pop()
        return "\n".join(self.out) + "\n"

    def stmt(self, lines: list[str], span, limit, indent: str) -> None:
        """Emit a statement: comments inside it go before, same-line ones after it."""
        self.comments(self.before(_end(span)), indent)
        lines = [indent + ln if ln else ln for ln in lines]
        lines[-1] += self.trailing(_end(span)[0], limit)
        self.out.extend(lines)

    def block(self, item, limit) -> None:
        body = item.body
        if isinstance(item, ast.MaterialDecl):
            header = f"material {item.name} : {item.model} {{"
        else:
            header = f"scene {item.name} {{"
        first = _start(body[0].span) if body else _end(item.span)
        taken = self.before(first)
        inline = [c for c in taken if c.line == item.span.line]
        self.out.append(header + "".join(" " + self._text(c) for c in inline))
        self.comments([c for c in taken if c.line != item.span.line], IND)
        for i, s in enumerate(body):
            nxt = _start(body[i + 1].span) if i + 1 < len(body) else _end(item.span)
            self.stmt(self.lines(s), s.span, nxt, IND)
        self.comments(self.before(_end(item.span)), IND)
        self.out.append("}" + self.trailing(_end(item.span)[0], limit))

    def lines(self, s) -> list[str]:
        if isinstance(s, ast.Assign):
            args = [f"{a.name}: {format_value(a.value)}" for a in s.args]
            one = f"{s.slot} = {s.technique}({', '.join(args)})"
            if len(IND + one) <= WIDTH or not args:
                return [one]
            head = f"{s.slot} = {s.technique}("
            filled = self.fill(head, args, ")")
            if filled:
                return filled
            return ([head] +
                    [IND + a + ("," if k + 1 < len(args) else "") for k, a in enumerate(args)] +
                    [")"])
        if isinstance(s, ast.Decl):
            typ = f" : {s.type}" if s.type is not None else ""
            val = f" = {format_value(s.value)}" if s.value is not None else ""
            return [f"{s.kind} {s.name}{typ}{val}"]
        if s.kind == "setting":
            return [f"{s.setting.name} = {format_value(s.setting.value)}"]
        if s.kind == "output":
            name, *path = (n.name for n in s.names)
            return [f"output {name} = {'.'.join(path)}"]
        return self.wrap(s.kind, [n.name for n in s.names])

    def fill(self, head: str, args: list[str], close: str) -> list[str] | None:
        """Arguments filled up to WIDTH, continuation lines aligned after the '(' -- or None
        when that column is too deep or an argument does not fit beside it."""
        col = len(IND + head)
        if col > WIDTH // 2:
            return None
        lines, cur = [], head
        for k, a in enumerate(args):
            piece = a + ("," if k + 1 < len(args) else close)
            if len(IND) + len(cur) + len(piece) + (0 if cur.endswith("(") else 1) > WIDTH \
                    and cur.strip() not in (head.strip(), ""):
                lines.append(cur)
                cur = " " * (col - len(IND)) + piece
            else:
                cur += ("" if cur.endswith("(") or not cur.strip() else " ") + piece
        lines.append(cur)
        if any(len(IND + ln) > WIDTH for ln in lines):
            return None
        return lines

    def wrap(self, word: str, names: list[str]) -> list[str]:
        """``use a, b, ...`` filled up to WIDTH; continuation lines indented once more."""
        lines, cur = [], word
        for k, n in enumerate(names):
            piece = n + ("," if k + 1 < len(names) else "")
            if cur.strip() != word and len(IND + cur + " " + piece) > WIDTH:
                lines.append(cur)
                cur = IND + piece
            else:
                cur += " " + piece
        lines.append(cur)
        return lines


def format_module(mod: ast.Module, text: str) -> str:
    return _Formatter(mod, text).run()


def format_source(text: str, file: str) -> str:
    """The canonical form of ``text`` (raises ShadergenError on a syntax error)."""
    return format_module(parse(text, file), text)
