"""Parse .sg source into the AST (shadergen.dsl.ast), with lark's LALR parser.

Before lark sees the text, ``prescan`` refuses what no valid program contains (NUL bytes, a
file over the size or token limit, brackets nested deeper than MAX_DEPTH), so hostile input gets a
clear diagnostic instead of a RecursionError or a long stall. A syntax error does not stop
the parse: each top-level item is then parsed on its own and a broken one left out, so
one run reports every syntax error of the file.
"""
from __future__ import annotations

import difflib
import functools
import gc
import itertools
import re

import lark

from ..errors import Diagnostic, ShadergenError, Span
from . import ast
from .reserved import DSL_KEYWORDS

MAX_SOURCE_BYTES = 2 * 1024 * 1024     # one file; docs/dsl.md "Limits"
# Tokens (names, numbers, strings, punctuation, comments) of one file: lark's LALR parser
# takes ~10 us a token here, so this bounds one file's parse to about 1.5 s whatever its
# shape (a 2 MiB one-line list is 1,000,000 tokens). checker.MAX_TOTAL_TOKENS bounds a
# program with its imports.
MAX_TOKENS = 150_000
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
NUMBER: /[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?(?:%|[A-Za-z]\w*)?/
NAME: /[^\W\d]\w*/
STRING: /"(?:[^"\\\x00-\x1f]|\\(?:["\\\/nt]|u[0-9a-fA-F]{4}))*"/
HEXCOLOR: /#\w+/
COMMENT: /\/\/[^\n]*/ | /\/\*(.|\n)*?\*\//
%import common.WS
%ignore WS
%ignore COMMENT
"""

# Digits are ASCII: \d would read Arabic-Indic or superscript digits as numbers
_NUMBER = re.compile(r"([+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?)(.*)", re.S)
_SCAN = re.compile(r'"(?:\\.|[^"\\\n])*"?|//[^\n]*|/\*.*?(?:\*/|\Z)|[(\[{]|[)\]}]|\w{%d,}'
                   % (MAX_WORD + 1), re.S)
# One match per token lark would see (a number with its unit, a comment, a string), to count
# them at C speed before the parser (MAX_TOKENS)
_TOKEN = re.compile(r'"(?:\\.|[^"\\\n])*"?|//[^\n]*|/\*.*?(?:\*/|\Z)|[+-]?(?:[0-9]+(?:\.[0-9]*)?'
                    r'|\.[0-9]+)(?:[eE][+-]?[0-9]+)?\w*|#?\w+|\S', re.S)
_LONE_CR = re.compile(r"\r(?!\n)")
_KEYWORDS = sorted(DSL_KEYWORDS - {"true", "false"})     # the statement keywords
_ESCAPES = {'"': '"', "\\": "\\", "/": "/", "n": "\n", "t": "\t"}


def _parser(callbacks: dict) -> lark.Lark:
    return lark.Lark(GRAMMAR, parser="lalr", propagate_positions=True, maybe_placeholders=True,
                     lexer_callbacks=callbacks, cache=_lark_cache())


def _lark_cache() -> str | bool:
    """Where lark keeps the analysed grammar (a build saves building the LALR tables, about
    45 ms): the build cache's folder (lark checks the grammar's hash inside the file, so a
    stale one is rebuilt). False, no cache, when that folder cannot be made."""
    from ..buildcache import cache_dir
    try:
        cache_dir().mkdir(parents=True, exist_ok=True)
    except OSError:
        return False
    return str(cache_dir() / "lark-dsl-grammar.cache")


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


def count_tokens(text: str, limit: int) -> int:
    """How many tokens `text` holds, counted up to limit + 1 (enough to say it is over)."""
    return sum(1 for _ in itertools.islice(_TOKEN.finditer(text), limit + 1))


def prescan(text: str, file: str) -> None:
    """Refuse hostile input cheaply, before the parser (raises ShadergenError)."""
    size = len(text.encode("utf-8", "surrogatepass"))
    if size > MAX_SOURCE_BYTES:
        raise ShadergenError([Diagnostic(
            f"file is {size} bytes; the limit is {MAX_SOURCE_BYTES} bytes", Span(file, 1, 1),
            hint="split the scene into several files joined with `import`",
            code="E-too-large")], sources={})
    if count_tokens(text, MAX_TOKENS) > MAX_TOKENS:
        raise ShadergenError([Diagnostic(
            f"file has more than {MAX_TOKENS} tokens (names, numbers, strings, punctuation, "
            f"comments), the limit for one file", Span(file, 1, 1),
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


def parse_tree(text: str, file: str) -> tuple[lark.Tree | None, list, list[Diagnostic]]:
    """The lark tree of what parses, the comment tokens, and every syntax error.

    A file that parses whole is parsed once. Otherwise each top-level item (from one line
    starting with import, material or scene, outside comments and strings, to the next) is
    parsed on its own and a broken one is left out, so the tree holds every item that is
    well formed and the work stays linear in the file's size however many errors it has;
    None when nothing could be recovered.
    """
    prescan(text, file)
    parser, comments = _grammar_parser()
    # a BOM is kept as a column; a lone CR (old Mac line ends) is a line end, as for editors
    work = " " + text[1:] if text.startswith("\ufeff") else text
    work = _LONE_CR.sub("\n", work)
    comments.clear()
    try:
        return parser.parse(work), list(comments), []
    except lark.exceptions.UnexpectedInput:
        pass
    return _parse_items(work, file, parser, comments)


_ITEM_SCAN = re.compile(r'"(?:\\.|[^"\\\n])*"?|//[^\n]*|/\*.*?(?:\*/|\Z)'
                        r'|^[ \t]*(?:import|material|scene)\b', re.M | re.S)


def _item_starts(work: str) -> list[int]:
    """Where top-level items start: line starts before import/material/scene that no comment
    or string covers (0 first, so text before the first item is a chunk of its own)."""
    starts = [m.start() for m in _ITEM_SCAN.finditer(work) if m.group()[:1] not in '"/']
    return sorted({0, *starts})


def _shift(tok_or_meta, lines: int, chars: int) -> None:
    """Move a token's or a tree's position from its chunk to the file (chunks start at a line
    start, so columns stay)."""
    for a, d in (("line", lines), ("end_line", lines), ("start_pos", chars), ("end_pos", chars)):
        v = getattr(tok_or_meta, a, None)
        if isinstance(v, int):
            setattr(tok_or_meta, a, v + d)


def _parse_items(work: str, file: str, parser, comments) -> tuple[lark.Tree | None, list,
                                                                  list[Diagnostic]]:
    starts = _item_starts(work)
    items, kept, diags, errors = [], [], [], 0
    for k, start in enumerate(starts):
        end = starts[k + 1] if k + 1 < len(starts) else len(work)
        chunk, lines = work[start:end], work.count("\n", 0, start)
        comments.clear()
        try:
            tree = parser.parse(chunk)
        except lark.exceptions.UnexpectedInput as e:
            errors += 1
            if errors <= MAX_SYNTAX_ERRORS:
                diags.append(_chunk_error(e, work, chunk, start, end, lines, file))
            continue
        for t in tree.iter_subtrees():
            _shift(t.meta, lines, start)
            for c in t.children:
                if isinstance(c, lark.Token):
                    _shift(c, lines, start)
        for c in comments:
            _shift(c, lines, start)
        items.extend(tree.children)
        kept.extend(comments)
    if errors > MAX_SYNTAX_ERRORS:
        diags.append(Diagnostic(f"too many syntax errors; stopped after {MAX_SYNTAX_ERRORS}",
                                severity="note", code="E-syntax"))
    return (lark.Tree("start", items) if items else None), kept, diags


def _chunk_error(e, work: str, chunk: str, start: int, end: int, lines: int,
                 file: str) -> Diagnostic:
    """The diagnostic of an error in one item, located in the file. An item that ends before
    it is complete (a '}' missing) is reported at the next item's first word, as a parse of
    the whole file would report it."""
    d, pos = _syntax_diag(e, chunk, file)
    if d.message == "unexpected end of file" and end < len(work):
        word = re.match(r"\s*(\w+)", work[end:])
        line, col = _line_col(work, end + word.start(1))
        return _err(f"unexpected {word.group(1)!r}", file, line, col, hint=(d.hint or "")
                    + "; a '}' may be missing before it", end_col=col + len(word.group(1)))
    span = d.span
    return Diagnostic(d.message, Span(span.file, span.line + lines, span.col,
                                      span.end_line + lines if span.end_line else None,
                                      span.end_col), d.severity, d.hint, d.code)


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
