"""Parse .sg source into the AST (shadergen.dsl.ast), with lark's LALR parser.

Before lark sees the text, ``prescan`` refuses what no valid program contains (NUL bytes, a
file over the size limit, brackets nested deeper than MAX_DEPTH), so hostile input gets a
clear diagnostic instead of a RecursionError or a long stall. A syntax error does not stop
the parse: the broken top-level item is blanked out and parsing resumes at the next item, so
one run reports every syntax error of the file.
"""
from __future__ import annotations

import difflib
import functools
import gc
import re

import lark

from ..errors import Diagnostic, ShadergenError, Span
from . import ast
from .reserved import DSL_KEYWORDS

MAX_SOURCE_BYTES = 2 * 1024 * 1024     # one file; docs/dsl.md "Limits"
MAX_DEPTH = 64                         # brackets ( [ { nested in one another
MAX_SYNTAX_ERRORS = 25
MAX_WORD = 255                         # characters of one name or number

GRAMMAR = r"""
start: _item*
_item: import_ | material | scene
import_: "import" STRING
material: "material" NAME ":" NAME "{" _mstmt* "}"
_mstmt: assign | uniform_decl | const_decl
assign: NAME "=" NAME "(" [arg ("," arg)* [","]] ")"
uniform_decl: "uniform" NAME ":" NAME ["=" value]
const_decl: "const" NAME [":" NAME] "=" value
arg: NAME ":" value
scene: "scene" NAME "{" _sstmt* "}"
_sstmt: use | targets | output | setting
use: "use" NAME ("," NAME)*
targets: "targets" NAME ("," NAME)*
output: "output" NAME "=" NAME "." NAME "." NAME
setting: NAME "=" value
?value: number | tuple | list | record | ident | uniform | auto | string | color
number: NUMBER
tuple: "(" value ("," value)+ [","] ")"
list: "[" [value ("," value)* [","]] "]"
record: "{" [field ("," field)* [","]] "}"
field: NAME ":" value
ident: NAME
uniform: "uniform" ["(" value ")"]
auto: "auto" ["(" value ")"]
string: STRING
color: HEXCOLOR
NUMBER: /[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?(?:%|[A-Za-z]\w*)?/
NAME: /[^\W\d]\w*/
STRING: /"(?:[^"\\\x00-\x1f]|\\(?:["\\\/nt]|u[0-9a-fA-F]{4}))*"/
HEXCOLOR: /#\w+/
COMMENT: /\/\/[^\n]*/ | /\/\*(.|\n)*?\*\//
%import common.WS
%ignore WS
%ignore COMMENT
"""

_NUMBER = re.compile(r"([+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?)(.*)", re.S)
_ITEM_START = re.compile(r"^[ \t]*(?:import|material|scene)\b", re.M)
_SCAN = re.compile(r'"(?:\\.|[^"\\\n])*"?|//[^\n]*|/\*.*?(?:\*/|\Z)|[(\[{]|[)\]}]|\w{%d,}'
                   % (MAX_WORD + 1), re.S)
_KEYWORDS = sorted(DSL_KEYWORDS - {"true", "false"})     # the statement keywords
_ESCAPES = {'"': '"', "\\": "\\", "/": "/", "n": "\n", "t": "\t"}


def _parser(callbacks: dict) -> lark.Lark:
    return lark.Lark(GRAMMAR, parser="lalr", propagate_positions=True, maybe_placeholders=True,
                     lexer_callbacks=callbacks, cache=False)


@functools.cache
def _grammar_parser() -> tuple[lark.Lark, list]:
    comments: list = []
    return _parser({"COMMENT": comments.append}), comments


def _err(msg, file, line, col, hint=None, code="E-syntax", end_col=None) -> Diagnostic:
    return Diagnostic(msg, Span(file, max(line, 1), max(col, 1),
                                line if end_col else None, end_col), hint=hint, code=code)


def _line_col(text: str, pos: int) -> tuple[int, int]:
    line = text.count("\n", 0, pos) + 1
    return line, pos - (text.rfind("\n", 0, pos) + 1) + 1


def prescan(text: str, file: str) -> None:
    """Refuse hostile input cheaply, before the parser (raises ShadergenError)."""
    size = len(text.encode("utf-8", "surrogatepass"))
    if size > MAX_SOURCE_BYTES:
        raise ShadergenError([Diagnostic(
            f"file is {size} bytes; the limit is {MAX_SOURCE_BYTES} bytes", Span(file, 1, 1),
            hint="split the scene into several files joined with `import`",
            code="E-too-large")], sources={})
    if "\0" in text:
        line, col = _line_col(text, text.index("\0"))
        raise ShadergenError([_err("file contains a NUL byte", file, line, col,
                                   hint="is this a binary file?", code="E-encoding")])
    depth = 0
    for m in _SCAN.finditer(text):
        tok = m.group()
        if len(tok) > MAX_WORD and tok[0] not in "\"/":
            line, col = _line_col(text, m.start())
            raise ShadergenError([_err(f"a name or number of {len(tok)} characters; the limit "
                                       f"is {MAX_WORD}", file, line, col, code="E-too-large")],
                                 sources={file: text})
        if tok in "([{":
            depth += 1
            if depth > MAX_DEPTH:
                line, col = _line_col(text, m.start())
                raise ShadergenError([_err(
                    f"brackets nested more than {MAX_DEPTH} deep", file, line, col,
                    hint="no material needs this much nesting; is the file generated wrong?",
                    code="E-too-deep")], sources={file: text})
        elif tok in ")]}":
            depth = max(0, depth - 1)


def _describe_expected(expected) -> str:
    pretty = {"NAME": "a name", "NUMBER": "a number", "STRING": "a string",
              "HEXCOLOR": "a colour", "LBRACE": "'{'", "RBRACE": "'}'", "LPAR": "'('",
              "RPAR": "')'", "LSQB": "'['", "RSQB": "']'", "COMMA": "','", "COLON": "':'",
              "EQUAL": "'='"}
    names = sorted({pretty.get(e, e.strip('"').lower()) for e in expected})
    return ", ".join(names[:10])


def _syntax_diag(e: lark.exceptions.UnexpectedInput, text: str, file: str
                 ) -> tuple[Diagnostic, int]:
    """The diagnostic of one lark error and the source offset it is at."""
    if isinstance(e, lark.exceptions.UnexpectedToken):
        tok = e.token
        if tok.type == "$END":
            pos = len(text)
            line, col = _line_col(text, pos)
            return _err("unexpected end of file", file, line, col, hint="expected " +
                        _describe_expected(getattr(e, "accepts", None) or e.expected)), pos
        shown = str(tok) if len(str(tok)) <= 40 else str(tok)[:40] + "..."
        expected = getattr(e, "accepts", None) or e.expected     # accepts: with keywords
        hint = f"expected {_describe_expected(expected)}" if expected else None
        prev = re.search(r"(\w+)\s*$", text[max(0, tok.start_pos - 80):tok.start_pos])
        for word in ([str(tok)] if tok.type == "NAME" else []) + ([prev.group(1)] if prev else []):
            close = difflib.get_close_matches(word, _KEYWORDS, n=1, cutoff=0.75)
            if close and word not in _KEYWORDS:
                hint = f"did you mean '{close[0]}'? ({hint})" if hint else f"did you mean '{close[0]}'?"
                break
        return _err(f"unexpected {shown!r}", file, tok.line, tok.column, hint=hint,
                    end_col=tok.end_column if tok.end_line == tok.line else None), tok.start_pos
    if isinstance(e, lark.exceptions.UnexpectedCharacters):
        pos = e.pos_in_stream
        ch = text[pos]
        hint = None
        if ch == '"':
            hint = "strings end on the same line; escapes are \\\" \\\\ \\/ \\n \\t \\uXXXX"
        elif ch in "-+":
            hint = "a sign must be followed by a number"
        return _err(f"unexpected character {ch!r}", file, e.line, e.column, hint=hint), pos
    pos = len(text)
    line, col = _line_col(text, pos)
    return _err("unexpected end of file", file, line, col, hint="a '}' may be missing"), pos


def _blank(text: str, start: int, end: int) -> str:
    """Replace text[start:end] by spaces, keeping newlines (so positions stay true)."""
    return text[:start] + re.sub(r"[^\n]", " ", text[start:end]) + text[end:]


def parse_tree(text: str, file: str) -> tuple[lark.Tree | None, list, list[Diagnostic]]:
    """The lark tree of what parses, the comment tokens, and every syntax error.

    After an error the broken top-level item (from the last item start before the error to
    the next one after it) is blanked out and the rest parsed again, so the tree holds every
    item that is well formed; None when nothing could be recovered.
    """
    prescan(text, file)
    parser, comments = _grammar_parser()
    diags: list[Diagnostic] = []
    work = " " + text[1:] if text.startswith("\ufeff") else text   # a BOM, kept as a column
    tree = None
    while True:
        comments.clear()
        try:
            tree = parser.parse(work)
            break
        except lark.exceptions.UnexpectedInput as e:
            d, pos = _syntax_diag(e, work, file)
            if diags and (d.span, d.message) == (diags[-1].span, diags[-1].message):
                break                                    # blanking did not get past it
            diags.append(d)
            if len(diags) >= MAX_SYNTAX_ERRORS:
                diags.append(Diagnostic(f"too many syntax errors; stopped after {len(diags)}",
                                        severity="note", code="E-syntax"))
                break
            starts = [m.start() for m in _ITEM_START.finditer(work)]
            start = max([s for s in starts if s <= pos], default=0)
            end = min([s for s in starts if s >= pos and s > start], default=len(work))
            work = _blank(work, start, end)
    return tree, list(comments), diags


def _module(tree, comments, file: str) -> ast.Module:
    mod = _Build(file).module(tree)
    mod.comments = [ast.Comment(str(c).rstrip() if str(c).startswith("//") else str(c),
                                c.line, c.column, c.end_line, c.start_pos, c.end_pos)
                    for c in comments]
    return mod


def parse_recovering(text: str, file: str) -> tuple[ast.Module | None, list[Diagnostic]]:
    """The module of every well-formed item, and the syntax errors (the checker's entry)."""
    # The parse allocates many small objects that all stay alive: collecting in between only
    # costs time (about a third on a 1,000-material scene), so the collector waits.
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        tree, comments, diags = parse_tree(text, file)
        return (_module(tree, comments, file) if tree is not None else None), diags
    finally:
        if was_enabled:
            gc.enable()


def parse(text: str, file: str) -> ast.Module:
    """The module; every syntax error of the file raised together (ShadergenError)."""
    mod, diags = parse_recovering(text, file)
    if diags:
        raise ShadergenError(diags, sources={file: text})
    return mod


def decode_string(tok: str) -> str:
    body, out, i = tok[1:-1], [], 0
    while i < len(body):
        ch = body[i]
        if ch == "\\":
            nxt = body[i + 1]
            if nxt == "u":
                out.append(chr(int(body[i + 2:i + 6], 16)))
                i += 6
                continue
            out.append(_ESCAPES[nxt])
            i += 2
            continue
        out.append(ch)
        i += 1
    return "".join(out)


class _Build:
    def __init__(self, file: str):
        self.file = file

    def span(self, m) -> Span:
        return Span(self.file, m.line, m.column, getattr(m, "end_line", None),
                    getattr(m, "end_column", None))

    def module(self, tree) -> ast.Module:
        return ast.Module(self.file, [getattr(self, str(t.data))(t) for t in tree.children])

    def import_(self, t) -> ast.Import:
        return ast.Import(decode_string(str(t.children[0])), self.span(t.meta))

    def material(self, t) -> ast.MaterialDecl:
        name, model, *body = t.children
        return ast.MaterialDecl(str(name), str(model),
                                [getattr(self, str(s.data))(s) for s in body],
                                self.span(t.meta), self.span(model))

    def assign(self, t) -> ast.Assign:
        slot, tech, *args = t.children
        return ast.Assign(str(slot), str(tech), [self.arg(a) for a in args if a is not None],
                          self.span(t.meta), self.span(tech))

    def uniform_decl(self, t) -> ast.Decl:
        name, typ, value = t.children
        return ast.Decl("uniform", str(name), str(typ),
                        self.value(value) if value is not None else None,
                        self.span(t.meta), self.span(typ))

    def const_decl(self, t) -> ast.Decl:
        name, typ, value = t.children
        return ast.Decl("const", str(name), str(typ) if typ is not None else None,
                        self.value(value), self.span(t.meta),
                        self.span(typ) if typ is not None else None)

    def arg(self, t) -> ast.Arg:
        name, value = t.children
        return ast.Arg(str(name), self.value(value), self.span(t.meta))

    def value(self, t) -> ast.Value:
        span, kind = self.span(t.meta), str(t.data)
        ch = t.children
        if kind == "number":
            num, unit = _NUMBER.fullmatch(str(ch[0])).groups()
            return ast.Value("number", float(num), unit, span=span, raw=num)
        if kind in ("tuple", "list"):
            return ast.Value(kind, [self.value(c) for c in ch if c is not None], span=span)
        if kind == "record":
            return ast.Value("record", [ast.Field(str(f.children[0]), self.value(f.children[1]),
                                                  self.span(f.meta))
                                        for f in ch if f is not None], span=span)
        if kind == "ident":
            return ast.Value("ident", str(ch[0]), span=span)
        if kind == "string":
            return ast.Value("string", decode_string(str(ch[0])), span=span)
        if kind == "color":
            return ast.Value("color", str(ch[0]).lower(), span=span)
        inner = ch[0] if ch else None
        if kind == "auto":
            return ast.Value("auto", self.value(inner) if inner is not None else None, span=span)
        return ast.Value("uniform", self.value(inner) if inner is not None else None, span=span)

    def scene(self, t) -> ast.SceneDecl:
        name, *stmts = t.children
        s = ast.SceneDecl(str(name), span=self.span(t.meta))
        for st in stmts:
            if st.data == "setting":
                s.body.append(ast.SceneStmt("setting", setting=self.arg(st),
                                            span=self.span(st.meta)))
            else:
                s.body.append(ast.SceneStmt(str(st.data), [ast.Name(str(n), self.span(n))
                                                           for n in st.children],
                                            span=self.span(st.meta)))
        return s
