"""#15, the DSL front end: slow inputs inside the limits, and the minor family (digits that
are not ASCII, CR line ends, an import naming a folder, an unreadable import without a
location, material names that one case-insensitive file system would make one folder).

Time is not measured here: the work is. Lark's work is linear in the characters it is given,
so "a check finishes in seconds" is "no text is given to lark more than a bounded number of
times" plus "what lark is given is bounded" (MAX_TOKENS per file, MAX_TOTAL_TOKENS per
program, counted before lark sees the text). `benchmarks/bench_hardening.py` prints the
times at the limits.
"""
from __future__ import annotations

import re

import pytest

from shadergen.dsl import check_source
from shadergen.dsl import checker as checker_mod
from shadergen.dsl import parser as parser_mod
from shadergen.dsl.parser import MAX_SYNTAX_ERRORS, parse_recovering
from shadergen.errors import ShadergenError
from shadergen.testing import EXAMPLES

MATERIAL = re.search(r"material .*?\n}\n", (EXAMPLES / "skin.sg").read_text(), re.S).group()
SCENE = "scene s { use m0 targets glsl }\n"


def materials(n: int) -> str:
    return "".join(MATERIAL.replace("material face", f"material m{i}", 1) for i in range(n))


def errors(text: str, file: str = "/tmp/x.sg") -> list:
    try:
        check_source(text, file)
    except ShadergenError as e:
        return e.diagnostics
    return []


@pytest.fixture
def fed(monkeypatch):
    """The characters lark's parser is given, summed over every parse of the run."""
    parser, comments = parser_mod._grammar_parser()
    total = [0]

    class Counting:
        def parse(self, text):
            total[0] += len(text)
            return parser.parse(text)
    monkeypatch.setattr(parser_mod, "_grammar_parser", lambda: (Counting(), comments))
    return total


# -- slow inputs ----------------------------------------------------------------------------
@pytest.mark.parametrize("size", [200, 800])
def test_syntax_errors_cost_two_parses_of_the_file_not_one_per_error(fed, size):
    text = materials(size) + "".join(f"material bad{i} : skin {{ s = x(a: ) }}\n"
                                     for i in range(30))
    mod, diags = parse_recovering(text, "x.sg")
    assert len(diags) == MAX_SYNTAX_ERRORS + 1          # 25 errors and the note
    assert len(mod.materials) == size                    # every good item kept
    # once whole (fails), once item by item: at most twice the text whatever the errors
    assert fed[0] <= 2 * len(text), (fed[0], len(text))


def test_recovery_work_is_linear_in_the_size(fed):
    def work(n):
        fed[0] = 0
        parse_recovering(materials(n) + "material bad : skin { s = x(a: ) }\n" * 30, "x.sg")
        return fed[0]
    small, large = work(100), work(400)
    assert large <= 4.2 * small                      # 4x the text, ~4x the work


@pytest.mark.parametrize("shape", ["list", "comments", "materials", "commas"])
def test_a_file_over_the_token_limit_is_refused_before_the_parser(fed, monkeypatch, shape):
    monkeypatch.setattr(parser_mod, "MAX_TOKENS", 2000)
    text = {"list": "material m : skin {\n const c = [" + ", ".join(["1.5"] * 1500) + "]\n}\n",
            "comments": "// a comment\n" * 2100,
            "materials": materials(200),
            "commas": "[" + "," * 3000 + "]"}[shape]
    d = errors(text)
    assert d and d[0].code == "E-too-large" and "2000 tokens" in d[0].message
    assert fed[0] == 0                               # refused before lark saw a character


def test_the_token_limit_counts_what_lark_would_see():
    text = 'material m : skin { s = t(a: 1.5e3mm, b: "x y", c: #ff00aa) } // c\n/* d */'
    toks = parser_mod.count_tokens(text, 10 ** 6)
    # material m : skin { s = t ( a : 1.5e3mm , b : "x y" , c : #ff00aa ) } // /*
    assert toks == 24


def test_a_program_over_the_total_token_limit_is_refused_at_the_import(tmp_path, monkeypatch,
                                                                        fed):
    monkeypatch.setattr(checker_mod, "MAX_TOTAL_TOKENS", 3000)
    for i in range(3):
        (tmp_path / f"lib{i}.sg").write_text(materials(40).replace("material m", f"material l{i}_"))
    imports = "".join(f'import "lib{i}.sg"\n' for i in range(3))
    d = errors(imports + SCENE.replace("m0", "l0_0"), str(tmp_path / "root.sg"))
    big = [x for x in d if x.code == "E-too-large"]
    assert big and "3000 tokens" in big[0].message
    assert big[0].span.file.endswith("root.sg") and big[0].span.line in (2, 3)
    # what was refused was never parsed: lark saw the root and at most two of the three
    assert fed[0] < len(imports) + 2.2 * len(materials(40))


# -- digits that are not ASCII --------------------------------------------------------------
@pytest.mark.parametrize("digits", ["٠٫٠٤", "٣", "0.٣", "²", "０.５", "۴"])
def test_digits_that_are_not_ascii_are_a_located_error_not_a_number(digits):
    text = MATERIAL.replace("f0: 0.028", f"f0: {digits}").replace("face", "m0") + SCENE
    d = errors(text)
    assert d and d[0].code in ("E-syntax", "E-unknown-name"), [x.message for x in d]
    assert d[0].span.line == 2 and "f0:" in text.splitlines()[1]


# -- line ends ------------------------------------------------------------------------------
@pytest.mark.parametrize("eol", ["\n", "\r\n", "\r"])
def test_lines_are_counted_the_same_for_lf_crlf_and_cr(eol):
    text = eol.join(["// one", "// two", "material m : skin {", "  specular = nope()",
                     "}", ""])
    d = [x for x in errors(text) if x.code == "E-unknown-technique"]
    assert d and (d[0].span.line, d[0].span.col) == (4, 14), d
    assert "specular = nope()" in d[0].render({"/tmp/x.sg": text})


def test_a_form_feed_does_not_move_the_excerpt_to_another_line():
    text = "// a\x0cb\nmaterial m : skin {\n  specular = nope()\n}\n"
    d = [x for x in errors(text) if x.code == "E-unknown-technique"][0]
    assert d.span.line == 3 and "specular = nope()" in d.render({"/tmp/x.sg": text})


# -- imports --------------------------------------------------------------------------------
@pytest.mark.parametrize("path", ["lib.sg/", "lib/.", "lib/..", "./", "lib.sg//"])
def test_an_import_naming_a_folder_is_a_located_error(tmp_path, path):
    (tmp_path / "lib.sg").write_text(materials(1))
    (tmp_path / "lib").mkdir()
    d = errors(f'import "{path}"\n' + SCENE, str(tmp_path / "root.sg"))
    imp = [x for x in d if x.code in ("E-import", "E-import-missing")]
    assert imp and imp[0].span is not None and imp[0].span.line == 1, [x.message for x in d]


def test_an_unreadable_import_is_located_at_the_import(tmp_path, monkeypatch):
    (tmp_path / "lib.sg").write_text(materials(1))
    real = checker_mod.read_regular

    def unreadable(path, limit):
        if str(path).endswith("lib.sg"):
            raise PermissionError(13, "Permission denied", str(path))
        return real(path, limit)
    monkeypatch.setattr(checker_mod, "read_regular", unreadable)
    d = errors('\n  import "lib.sg"\n' + SCENE, str(tmp_path / "root.sg"))
    io = [x for x in d if x.code == "E-io"]
    assert io and io[0].span is not None, [x.to_json() for x in d]
    assert (io[0].span.file.endswith("root.sg"), io[0].span.line, io[0].span.col) == \
        (True, 2, 3)
    assert "Permission denied" in io[0].message


def test_a_fifo_import_is_located_and_does_not_block(tmp_path):
    import os
    os.mkfifo(tmp_path / "lib.sg")
    d = errors('import "lib.sg"\n' + SCENE, str(tmp_path / "root.sg"))
    assert any(x.span and x.span.line == 1 and "regular file" in x.message for x in d)


# -- names one case-insensitive file system would merge ---------------------------------------
@pytest.mark.parametrize("a,b", [("Face", "face"), ("skin", "SKIN"), ("Ab_c", "aB_C")])
def test_materials_differing_only_in_case_are_refused(a, b):
    text = (MATERIAL.replace("material face", f"material {a}", 1) +
            MATERIAL.replace("material face", f"material {b}", 1) +
            f"scene s {{ use {a}, {b} targets glsl }}\n")
    d = [x for x in errors(text) if x.code == "E-duplicate"]
    assert d and f"'{b}' differs from material '{a}' only in case" in d[0].message
    assert d[0].span.line == MATERIAL.count("\n") + 1


def test_materials_with_different_names_still_check():
    text = materials(2) + "scene s { use m0, m1 targets glsl }\n"
    assert errors(text) == [] or all(x.severity != "error" for x in errors(text))


def test_an_import_over_the_file_token_limit_is_refused_at_the_import(tmp_path, monkeypatch,
                                                                      fed):
    monkeypatch.setattr(parser_mod, "MAX_TOKENS", 500)
    monkeypatch.setattr(checker_mod, "MAX_TOKENS", 500)
    (tmp_path / "big.sg").write_text(materials(20))          # 660 tokens
    d = errors('import "big.sg"\n' + SCENE, str(tmp_path / "root.sg"))
    big = [x for x in d if x.code == "E-too-large"]
    assert big and "500 tokens" in big[0].message and big[0].span.line == 1
    assert fed[0] < 100                                       # big.sg never reached lark
