"""Property tests of the material language (hypothesis).

1. Random syntax trees printed with random layout (whitespace, comments, trailing commas,
   number spellings) parse back to the same tree; ``fmt`` keeps the tree and the comments and
   is idempotent.
2. Random programs that are valid against the catalogue check clean, and check to the same IR
   after ``fmt``.
3. Mutated valid programs (truncated, swapped, random bytes inserted) give diagnostics with
   exit code 2 or a valid program -- never another exception, never a hang -- through
   check_file/check_source for many cases and through the CLI for a few.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tempfile
from contextlib import contextmanager
from pathlib import Path

from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from shadergen.cli import main
from shadergen.dsl import ast, check_file, check_source
from shadergen.dsl.fmt import format_source
from shadergen.dsl.parser import parse
from shadergen.dsl.reserved import DSL_KEYWORDS
from shadergen.errors import ExitCode, ShadergenError

from dsl_support import CASES, CAT, ROOT

SCALE = int(os.environ.get("SHADERGEN_PROPS_SCALE", "1"))
HEALTH = [HealthCheck.too_slow, HealthCheck.data_too_large]
PROPS = settings(max_examples=60 * SCALE, deadline=None, suppress_health_check=HEALTH)
FILE = "prop.sg"


@contextmanager
def no_hang(seconds: int = 10):
    """Fail (instead of hanging the suite) if the block runs longer than `seconds`."""
    def boom(*_):
        raise AssertionError(f"took more than {seconds} s: a hang")
    old = signal.signal(signal.SIGALRM, boom)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


# -- 1. syntax trees with random layout -------------------------------------------------------
names = st.from_regex(r"[a-z][a-z0-9_]{0,7}", fullmatch=True).filter(
    lambda s: s not in DSL_KEYWORDS)
numbers = st.builds(lambda x, u: ast.Value("number", x, u),
                    st.floats(allow_nan=False, allow_infinity=False),
                    st.sampled_from(["", "", "", "mm", "deg", "%", "m"]))
leaves = st.one_of(
    numbers,
    st.builds(lambda n: ast.Value("ident", n), names),
    st.builds(lambda s: ast.Value("string", s),
              st.text(st.characters(blacklist_categories=("Cs",)), max_size=8)),
    st.builds(lambda h: ast.Value("color", "#" + h),
              st.from_regex(r"[0-9a-f]{6}([0-9a-f]{2})?", fullmatch=True)),
)


def _fields(d):
    return ast.Value("record", [ast.Field(k, v) for k, v in d.items()])


values = st.recursive(leaves, lambda kids: st.one_of(
    st.builds(lambda xs: ast.Value("tuple", xs), st.lists(kids, min_size=2, max_size=4)),
    st.builds(lambda xs: ast.Value("list", xs), st.lists(kids, max_size=4)),
    st.builds(_fields, st.dictionaries(names, kids, max_size=3)),
), max_leaves=8)
arg_values = st.one_of(values, st.builds(lambda v: ast.Value("uniform", v),
                                         st.none() | values))
args = st.dictionaries(names, arg_values, max_size=4).map(
    lambda d: [ast.Arg(k, v) for k, v in d.items()])
assigns = st.builds(ast.Assign, names, names, args)
decls = st.one_of(
    st.builds(lambda n, t, v: ast.Decl("uniform", n, t, v), names, names, st.none() | values),
    st.builds(lambda n, t, v: ast.Decl("const", n, t, v), names, st.none() | names, values))
materials = st.builds(ast.MaterialDecl, names, names, st.lists(assigns | decls, max_size=4))
scene_stmts = st.one_of(
    st.builds(lambda k, ns: ast.SceneStmt(k, [ast.Name(n) for n in ns]),
              st.sampled_from(["use", "targets"]), st.lists(names, min_size=1, max_size=5)),
    st.builds(lambda n, v: ast.SceneStmt("setting", setting=ast.Arg(n, v)), names, values))
scenes = st.builds(ast.SceneDecl, names, st.lists(scene_stmts, max_size=4))
imports = st.builds(ast.Import, st.text(st.characters(blacklist_categories=("Cs",)),
                                        min_size=1, max_size=10))
modules = st.builds(lambda items: ast.Module(FILE, items),
                    st.lists(st.one_of(imports, materials, scenes), max_size=5))

COMMENT_TEXT = st.text(st.sampled_from("abc xyz{}()material:=,#\"'"), max_size=12)


class Printer:
    """Print a tree with random but valid layout, drawing choices from `rnd`."""

    def __init__(self, rnd, comments):
        self.rnd, self.comments = rnd, comments

    def sep(self) -> str:
        r = self.rnd.random()
        if r < 0.06:
            return f" /*{self.rnd.choice(self.comments)}*/ "
        if r < 0.10:
            return f" //{self.rnd.choice(self.comments)}\n"
        return self.rnd.choice([" ", " ", "  ", "\n", "\t", "\n\n  "])

    def join(self, toks) -> str:
        return "".join(t + self.sep() for t in toks)

    def trailing_comma(self) -> list[str]:
        return [","] if self.rnd.random() < 0.3 else []

    def number(self, x: float) -> str:
        forms = [repr(x), "%.17e" % x]
        if x.is_integer() and abs(x) < 1e15:
            forms.append(str(int(x)) if x or str(x)[0] != "-" else "-0.0")
        return self.rnd.choice(forms)

    def string(self, s: str) -> str:
        out = []
        for ch in s:
            if ch in '"\\' or ord(ch) < 32 or (self.rnd.random() < 0.2 and ord(ch) < 0x10000):
                out.append(f"\\u{ord(ch):04x}" if ch not in '"\\' or self.rnd.random() < 0.5
                           else "\\" + ch)
            else:
                out.append(ch)
        return '"' + "".join(out) + '"'

    def seq(self, items, open_, close) -> list[str]:
        toks = [open_]
        for k, it in enumerate(items):
            toks += it
            if k + 1 < len(items):
                toks.append(",")
        if items:
            toks += self.trailing_comma()
        return toks + [close]

    def value(self, v: ast.Value) -> list[str]:
        k = v.kind
        if k == "number":
            return [self.number(v.value) + v.unit]
        if k == "ident":
            return [v.value]
        if k == "string":
            return [self.string(v.value)]
        if k == "color":
            return [v.value.upper() if self.rnd.random() < 0.5 else v.value]
        if k == "tuple":
            return self.seq([self.value(x) for x in v.value], "(", ")")
        if k == "list":
            return self.seq([self.value(x) for x in v.value], "[", "]")
        if k == "record":
            return self.seq([[f.name, ":"] + self.value(f.value) for f in v.value], "{", "}")
        return ["uniform"] + (["("] + self.value(v.value) + [")"] if v.value else [])

    def module(self, m: ast.Module) -> str:
        toks: list[str] = []
        for it in m.items:
            if isinstance(it, ast.Import):
                toks += ["import", self.string(it.path)]
            elif isinstance(it, ast.MaterialDecl):
                toks += ["material", it.name, ":", it.model, "{"]
                for s in it.body:
                    if isinstance(s, ast.Assign):
                        toks += [s.slot, "=", s.technique] + self.seq(
                            [[a.name, ":"] + self.value(a.value) for a in s.args], "(", ")")
                    else:
                        toks += [s.kind, s.name]
                        toks += [":", s.type] if s.type is not None else []
                        toks += ["="] + self.value(s.value) if s.value is not None else []
                toks.append("}")
            else:
                toks += ["scene", it.name, "{"]
                for s in it.body:
                    if s.kind == "setting":
                        toks += [s.setting.name, "="] + self.value(s.setting.value)
                    else:
                        toks.append(s.kind)
                        for k, n in enumerate(s.names):
                            toks += [n.name] + ([","] if k + 1 < len(s.names) else [])
                toks.append("}")
        return self.rnd.choice(["", "// head\n", "\n"]) + self.join(toks)


def comment_texts(mod: ast.Module) -> list[str]:
    return sorted(c.text for c in mod.comments)


@PROPS
@given(modules, st.randoms(use_true_random=False), st.lists(COMMENT_TEXT, min_size=1, max_size=3))
def test_random_programs_parse_back_and_fmt_round_trips(mod, rnd, comments):
    src = Printer(rnd, comments).module(mod)
    parsed = parse(src, FILE)
    assert parsed == mod, src
    out = format_source(src, FILE)
    again = parse(out, FILE)
    assert again == parsed, out                      # parse(fmt(x)) == parse(x)
    assert comment_texts(again) == comment_texts(parsed), out
    assert format_source(out, FILE) == out           # idempotent


# -- 2. programs valid against the catalogue ------------------------------------------------
@st.composite
def valid_programs(draw) -> str:
    """A program the checker must accept, using the real and the test techniques."""
    mats = []
    for i in range(draw(st.integers(1, 4))):
        model = draw(st.sampled_from(["skin", "hair"]))
        body = []
        if model == "skin":
            a = []
            if draw(st.booleans()):
                a.append(f"f0: {draw(st.floats(0, 1)):.6g}")
            if draw(st.booleans()):
                a.append(f"f0: {draw(st.integers(0, 100))}%" if not a else
                         f"big_lobe: {draw(st.integers(1, 2048))}")
            if draw(st.booleans()):
                a.append(draw(st.sampled_from(["intensity: uniform", "intensity: uniform(0.5)",
                                               "light_color: #ff8800",
                                               "light_pos: (1m, 200cm, -3m)"])))
            body.append(f"specular = skin_oily_blinn_phong({', '.join(a)})")
            sa = [f"strength: {draw(st.floats(0, 1)):.4g}",
                  f"radius: {draw(st.integers(0, 100))}mm",
                  f"taps: {draw(st.integers(1, 64))}",
                  "profile: " + draw(st.sampled_from(["d_eon_six_gaussian", "single_gaussian"])),
                  "gaussians: [" + ", ".join(
                      f"{{variance: {v}, weights: ({v}, 0, 1)}}"
                      for v in draw(st.lists(st.sampled_from([0, 0.5, 1]), min_size=1,
                                             max_size=8))) + "]"]
            if draw(st.booleans()):               # strength is required: always given
                rest = draw(st.lists(st.sampled_from(sa[1:]), unique=True))
                body.append("sss = fake_sss(" + ", ".join(draw(st.permutations([sa[0]] + rest)))
                            + ")")
            if draw(st.booleans()):
                body.append("uniform camera_pos : vec3 = (0, 0, 4)")
        else:
            body.append(f"specular = fake_hair_spec(shift: {draw(st.floats(-1, 1)):.3g})")
        mats.append(f"material m{i} : {model} {{\n  " + "\n  ".join(body) + "\n}")
    used = draw(st.lists(st.sampled_from([f"m{i}" for i in range(len(mats))]), min_size=1,
                         unique=True))
    settings_ = draw(st.lists(st.sampled_from(["resolution = (64, 32)", "precision = medium",
                                               "error_budget = 1e-3"]), unique=True))
    scene = ("scene s {\n  use " + ", ".join(used) + "\n  targets "
             + draw(st.sampled_from(["glsl", "opencl", "glsl, opencl"])) + "\n  "
             + "\n  ".join(settings_) + "\n}\n")
    return "\n".join(mats) + "\n" + scene


@PROPS
@given(valid_programs())
def test_valid_programs_check_and_fmt_keeps_their_ir(src):
    prog = check_source(src, FILE, catalog=CAT)
    assert not [w for w in prog.warnings if w.code != "W-unused-material"], prog.warnings
    formatted = format_source(src, FILE)
    assert check_source(formatted, FILE, catalog=CAT).to_json() == prog.to_json()


# -- 3. mutations: diagnostics only --------------------------------------------------------
SEEDS = [p.read_bytes() for p in sorted((CASES / "ok").glob("*.sg")) +
         sorted((CASES / "errors").glob("*.sg")) + sorted((ROOT / "examples").glob("*.sg"))]
JUNK = st.one_of(st.binary(min_size=1, max_size=6),
                 st.sampled_from([b"\xff", b"\xc3", b"\0", b"{", b"}", b"(", b"[" * 200, b'"',
                                  b"/*", b"*/", b"//", b"\n", b"uniform", b"material", b"#",
                                  b"1e999", b"-", b",", b":", b"=", b"\xe2\x80\xa8"]))


@st.composite
def mutated(draw) -> bytes:
    data = bytearray(draw(st.sampled_from(SEEDS)))
    for _ in range(draw(st.integers(1, 4))):
        op = draw(st.sampled_from(["truncate", "swap", "insert", "delete", "dup"]))
        n = len(data)
        i, j = sorted(draw(st.tuples(st.integers(0, n), st.integers(0, n))))
        if op == "truncate":
            data = data[:i]
        elif op == "swap" and n >= 2:
            a, b = draw(st.integers(0, n - 1)), draw(st.integers(0, n - 1))
            data[a], data[b] = data[b], data[a]
        elif op == "insert":
            data[i:i] = draw(JUNK)
        elif op == "delete":
            del data[i:j]
        elif op == "dup":
            data[i:i] = data[i:j][:2000]
    return bytes(data)


def assert_only_diagnostics(fn):
    try:
        with no_hang():
            fn()
    except ShadergenError as e:
        assert e.exit_code == ExitCode.BAD_INPUT
        assert e.diagnostics
        text = str(e)                           # rendering the carets must not fail either
        assert ": error: " in text
        json.loads(e.to_json())
        for d in e.diagnostics:
            assert d.span is None or (d.span.line >= 1 and d.span.col >= 1)


@settings(max_examples=150 * SCALE, deadline=None, suppress_health_check=HEALTH)
@given(mutated())
def test_mutated_programs_give_only_diagnostics(data):
    with tempfile.TemporaryDirectory() as d:
        f = Path(d) / "m.sg"
        f.write_bytes(data)
        assert_only_diagnostics(lambda: check_file(f, catalog=CAT))
        assert_only_diagnostics(lambda: format_source(data.decode("utf-8", "replace"), "m.sg"))
    text = data.decode("utf-8", "replace")
    assert_only_diagnostics(lambda: check_source(text, "m.sg", catalog=CAT))


@settings(max_examples=12 * SCALE, deadline=None, suppress_health_check=HEALTH)
@given(mutated())
def test_mutated_programs_through_the_cli(data):
    with tempfile.TemporaryDirectory() as d:
        f = Path(d) / "m.sg"
        f.write_bytes(data)
        runner = CliRunner()
        with no_hang():
            for argv, ok in ((["check", str(f)], {0, 2}), (["check", "--json", str(f)], {0, 2}),
                             (["fmt", "--check", str(f)], {0, 1, 2})):
                r = runner.invoke(main, argv)
                assert r.exit_code in ok, r.output
                assert r.exception is None or isinstance(r.exception, SystemExit), r.output
                assert "Traceback" not in r.output
                if "--json" in argv:
                    assert json.loads(r.stdout)["exit_code"] == r.exit_code


def test_hostile_files_through_the_real_entry_point(tmp_path):
    """A subprocess, as a build pipeline runs it: exit 2 and a diagnostic, no traceback."""
    cases = {"utf8.sg": b"material m : skin { \xff }", "nul.sg": b"scene s {\0}",
             "deep.sg": b"scene s { x = " + b"[" * 10000 + b"}",
             "trunc.sg": SEEDS[0][: len(SEEDS[0]) // 2]}
    for name, data in cases.items():
        (tmp_path / name).write_bytes(data)
        r = subprocess.run([sys.executable, "-m", "shadergen", "check", str(tmp_path / name)],
                           capture_output=True, text=True, timeout=60)
        assert r.returncode == 2, (name, r.stderr)
        assert f"{name}:" in r.stderr and ": error: " in r.stderr
        assert "Traceback" not in r.stderr
