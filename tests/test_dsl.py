"""The material language: grammar, checker, diagnostics, imports, hostile input, CLI.

Fixtures live in tests/dsl_cases/: ok/*.sg must check clean; errors/*.sg carry their expected
error codes on the first line (``// expect: E-a E-b``, as a multiset); techniques/ holds two
made-up technique declarations that exercise every parameter type.
"""
from __future__ import annotations

import dataclasses
import json
import re
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner

from shadergen import ir
from shadergen.cli import main
from shadergen.dsl import check_file, check_source
from shadergen.dsl.fmt import format_source
from shadergen.dsl.parser import MAX_DEPTH, MAX_SOURCE_BYTES, parse
from shadergen.dsl.reserved import name_problem, reserved_words
from shadergen.errors import ExitCode, ShadergenError

from dsl_support import CASES, CAT, ROOT  # noqa: F401  (test_dsl_props shares them)


def errors_of(fn) -> list:
    """The error diagnostics (not warnings) of a call that must fail with exit code 2."""
    with pytest.raises(ShadergenError) as ei:
        fn()
    assert ei.value.exit_code == ExitCode.BAD_INPUT
    return [d for d in ei.value.diagnostics if d.severity == "error"]


def codes(diags) -> list[str]:
    return sorted(d.code for d in diags if d.severity == "error")


# -- fixtures -------------------------------------------------------------------------------
@pytest.mark.parametrize("path", sorted((CASES / "errors").glob("*.sg")), ids=lambda p: p.stem)
def test_error_fixture_reports_exactly_its_codes(path):
    want = sorted(re.match(r"// expect: (.*)", path.read_text()).group(1).split())
    with pytest.raises(ShadergenError) as ei:
        check_file(path, catalog=CAT)
    diags = ei.value.diagnostics
    assert codes(diags) == want, "\n".join(d.render() for d in diags)
    for d in diags:            # every diagnostic points into the file, rendered with a caret
        assert d.span is not None and d.span.file == str(path)
        text = ShadergenError([d], sources={str(path): path.read_text()}).__str__()
        assert re.match(rf"{re.escape(str(path))}:\d+:\d+: (error|warning): ", text)
        assert "^" in text


@pytest.mark.parametrize("path", sorted((CASES / "ok").glob("*.sg")), ids=lambda p: p.stem)
def test_ok_fixture_checks_clean(path):
    prog = check_file(path, catalog=CAT)
    assert prog.scenes and not [w for w in prog.warnings if w.severity == "error"]


def test_showcase_and_todays_syntax_still_valid():
    prog = check_file(ROOT / "examples" / "showcase.sg")
    face = prog.scene("showcase").materials[0].uses[0].params
    assert face["intensity"].uniform and face["intensity"].value == 0.18
    assert face["light_pos"].uniform and face["light_pos"].value == [2.0, 3.0, 4.0]
    assert face["f0"].value == 0.028 and not face["f0"].uniform
    prog = check_file(CASES / "ok" / "today_syntax.sg")
    sc = prog.scene("showcase")
    assert sc.resolution == (128, 96) and sc.targets == ["glsl", "opencl"]
    assert [m.name for m in sc.materials] == ["face", "other"]
    assert sc.materials[0].uses[0].params["camera_pos"].value == [0.0, 0.0, 5.0]


def test_rich_values_resolve_to_typed_ir():
    prog = check_file(CASES / "ok" / "rich.sg", catalog=CAT)
    sc = prog.scene("village")
    assert sc.settings == {"precision": "medium", "error_budget": 1e-4}
    assert sc.resolution == (256, 128)
    spec, sss = sc.materials[0].uses
    s, p = spec.params, sss.params
    assert s["f0"].value == 0.028                                  # 2.8%
    assert s["light_color"].value[0] == 1.0                        # #ffcc88, sRGB -> linear
    assert s["light_color"].value[1] == pytest.approx(((0xcc / 255 + 0.055) / 1.055) ** 2.4)
    assert (s["intensity"].uniform, s["intensity"].binding, s["intensity"].value) == \
        (True, "spec", 0.2)
    assert (s["light_pos"].uniform, s["light_pos"].value) == (True, [1.0, 2.0, 3.0])  # 300cm
    assert (s["camera_pos"].uniform, s["camera_pos"].binding) == (False, "camera_pos")
    assert p["profile"].value == "single_gaussian" and p["jitter"].value == "vpos_alternating"
    assert p["taps"].value == 13 and isinstance(p["taps"].value, int)
    assert p["enabled"].value is False
    assert p["radius"].value == 0.0025                              # 2.5mm in m
    assert p["angle"].value == pytest.approx(3.141592653589793 / 2)  # 90deg in rad
    assert p["offsets"].value[2] == [-0.25, 0.0]
    assert p["gaussians"].value[1] == {"variance": 0.0484, "weights": [1.0, 0.0, 0.0]}
    assert p["tint"].value == [1.0, 1.0, 1.0] and p["tint"].span is None   # default
    assert sc.materials[0].uniforms == {"light_pos": "vec3", "spec": "float"}


def test_range_message_states_range_and_unit():
    src = ("material m : skin { sss = fake_sss(strength: 1, radius: 20cm) }\n"
           "scene s { use m }\n")
    (d,) = errors_of(lambda: check_source(src, "r.sg", catalog=CAT))
    assert d.code == "E-range" and "0.2 m (20cm)" in d.message
    assert d.hint == "allowed range is [0, 0.1] m"
    assert (d.span.line, d.span.col) == (1, 57)


def test_did_you_mean_hints():
    src = ("material m : skni { specular = skin_oily_blin_phong() }\n"
           "material n : skin { specular = skin_oily_blinn_phong(small_lobes: 3) }\n"
           "scene s { use m, nn  targets opencl_c }\n")
    hints = {d.code: d.hint for d in errors_of(lambda: check_source(src, "h.sg"))}
    assert hints["E-unknown-model"] == "did you mean 'skin'?"
    assert hints["E-unknown-technique"] == "did you mean 'skin_oily_blinn_phong'?"
    assert hints["E-unknown-param"] == "did you mean 'small_lobe'?"
    assert hints["E-unknown-material"] == "did you mean 'n'?"
    assert hints["E-unknown-target"] == "did you mean 'opencl'?"


def test_missing_required_argument_names_it():
    src = "material m : skin { sss = fake_sss() }\nscene s { use m }\n"
    (d,) = errors_of(lambda: check_source(src, "m.sg", catalog=CAT))
    assert d.code == "E-missing-arg" and "strength" in d.message and "strength: 0.5" in d.hint


def test_all_errors_of_a_file_in_one_run():
    lines = [f"material m{i} : skin {{ specular = skin_oily_blinn_phong(f0: {i + 2}) }}"
             for i in range(12)]
    src = "\n".join(lines) + "\nscene s { use " + ", ".join(f"m{i}" for i in range(12)) + " }\n"
    diags = errors_of(lambda: check_source(src, "many.sg"))
    assert codes(diags) == ["E-range"] * 12
    assert [d.span.line for d in diags] == list(range(1, 13))


def test_several_syntax_errors_in_one_run():
    diags = errors_of(lambda: check_file(CASES / "errors" / "syntax_many.sg", catalog=CAT))
    assert [d.span.line for d in diags] == [2, 3, 4]
    assert "expected" in diags[0].hint


def test_unused_material_and_declaration_warnings():
    src = ("material used : skin { specular = skin_oily_blinn_phong() const nothing = 1 }\n"
           "material spare : skin { specular = skin_oily_blinn_phong() }\n"
           "scene s { use used }\n")
    prog = check_source(src, "w.sg")
    assert sorted(w.code for w in prog.warnings) == ["W-unused-decl", "W-unused-material"]
    assert all(w.severity == "warning" for w in prog.warnings)


def test_uniform_declaration_feeds_parameters_of_its_name():
    src = ("material m : skin {\n  specular = skin_oily_blinn_phong()\n"
           "  uniform light_pos : vec3 = (0, 10, 0)\n  const big_lobe = 300\n}\n"
           "scene s { use m }\n")
    p = check_source(src, "u.sg").scene(None).materials[0].uses[0].params
    assert (p["light_pos"].uniform, p["light_pos"].value, p["light_pos"].span.line) == \
        (True, [0.0, 10.0, 0.0], 3)
    assert (p["big_lobe"].uniform, p["big_lobe"].value) == (False, 300.0)


# -- imports ---------------------------------------------------------------------------------
def test_imports_resolve_relative_to_the_importing_file():
    prog = check_file(CASES / "imports" / "scene.sg")
    sc = prog.scene("imported")
    assert [m.name for m in sc.materials] == ["face", "shiny"]
    assert sc.materials[0].uses[0].params["f0"].value == 0.03
    assert [Path(f).name for f in prog.imports] == ["common.sg", "skin.sg", "more.sg"]
    assert len(prog.scenes) == 1          # scenes of imported files are not the program's
    assert not prog.warnings              # unused materials of imports are not warned about


def test_import_cycle_is_detected():
    (d,) = errors_of(lambda: check_file(CASES / "imports" / "cycle" / "a.sg"))
    assert d.code == "E-import-cycle" and "a.sg -> b.sg -> a.sg" in d.message
    assert Path(d.span.file).name == "b.sg" and d.span.line == 1


def test_import_outside_the_folder_is_refused_unless_allowed():
    path = CASES / "imports" / "inner" / "scene.sg"
    (d,) = errors_of(lambda: check_file(path))
    assert d.code == "E-import-outside" and "--allow-outside-imports" in d.hint
    assert check_file(path, allow_outside_imports=True).scene("inner").materials[0].name == "face"
    r = CliRunner().invoke(main, ["check", str(path)])
    assert r.exit_code == 2 and "outside the scene's folder" in r.output
    r = CliRunner().invoke(main, ["check", str(path), "--allow-outside-imports"])
    assert r.exit_code == 0, r.output


def test_import_through_a_symlink_out_of_the_folder_is_refused(tmp_path):
    (tmp_path / "scene").mkdir()
    (tmp_path / "secret.sg").write_text("material x : skin { }\n")
    (tmp_path / "scene" / "link.sg").symlink_to(tmp_path / "secret.sg")
    (tmp_path / "scene" / "main.sg").write_text('import "link.sg"\nscene s { use x }\n')
    (d,) = errors_of(lambda: check_file(tmp_path / "scene" / "main.sg"))
    assert d.code == "E-import-outside"


def test_missing_import_and_duplicate_across_files():
    (d,) = errors_of(lambda: check_file(CASES / "imports" / "missing.sg"))
    assert d.code == "E-import-missing" and d.hint == "did you mean 'skin.sg'?"
    (d,) = errors_of(lambda: check_file(CASES / "imports" / "dup.sg"))
    assert d.code == "E-duplicate" and "skin.sg:2:1" in d.hint


# -- hostile input ---------------------------------------------------------------------------
def test_invalid_utf8_and_nul_bytes_are_refused(tmp_path):
    f = tmp_path / "bad.sg"
    f.write_bytes(b"material m : skin {\n  // caf\xe9\n}\n")
    (d,) = errors_of(lambda: check_file(f))
    assert d.code == "E-encoding" and (d.span.line, d.span.col) == (2, 9)
    assert "0xe9" in d.message
    f.write_bytes(b"scene s {\n use\0 m }\n")
    (d,) = errors_of(lambda: check_file(f))
    assert d.code == "E-encoding" and "NUL" in d.message and d.span.line == 2
    (d,) = errors_of(lambda: check_source("scene s { \0 }", "nul.sg"))
    assert d.code == "E-encoding"
    r = CliRunner().invoke(main, ["check", str(f)])
    assert r.exit_code == 2 and "NUL byte" in r.output and r.exception.__class__ is SystemExit


def test_many_megabyte_file_is_refused(tmp_path):
    f = tmp_path / "huge.sg"
    line = "// " + "x" * 1000 + "\n"
    f.write_text(line * (3 * MAX_SOURCE_BYTES // len(line)))
    (d,) = errors_of(lambda: check_file(f))
    assert d.code == "E-too-large" and str(MAX_SOURCE_BYTES) in d.message
    (d,) = errors_of(lambda: check_source(f.read_text(), "huge.sg"))
    assert d.code == "E-too-large"


@pytest.mark.parametrize("opener,closer", [("(", ")"), ("[", "]"), ("{", "}")])
def test_nesting_thousands_deep_is_a_clear_error(opener, closer):
    value = opener * 5000 + "1" + closer * 5000
    src = f"material m : skin {{ specular = skin_oily_blinn_phong(f0: {value}) }}\n"
    (d,) = errors_of(lambda: check_source(src, "deep.sg"))
    assert d.code == "E-too-deep" and str(MAX_DEPTH) in d.message
    with pytest.raises(ShadergenError):
        format_source(src, "deep.sg")


def test_nesting_at_the_limit_still_parses():
    depth = MAX_DEPTH - 2         # material { and call ( use two levels
    value = "[" * depth + "1" + "]" * depth
    parse(f"material m : skin {{ s = t(a: {value}) }}", "ok.sg")


def test_overlong_names_and_import_paths_are_refused_briefly():
    (d,) = errors_of(lambda: check_source("material " + "a" * 100000 + " : skin {}", "l.sg"))
    assert d.code == "E-too-large" and "100000 characters" in d.message
    diags = errors_of(lambda: check_source('import "' + "a" * 300 + '.sg"\nscene s {}', "l.sg"))
    assert [d.code for d in diags] == ["E-import"] and len(diags[0].message) < 200


def test_generated_one_line_files_get_no_megabyte_excerpts():
    line = " ".join(f"material m{i} : skin {{ specular = skin_oily_blinn_phong(f0: 9) }}"
                    for i in range(500)) + " scene s { use m1 }"
    with pytest.raises(ShadergenError) as ei:
        check_source(line, "one_line.sg")
    text = str(ei.value)
    assert "more diagnostic(s) not shown" in text     # capped at MAX_DIAGNOSTICS
    assert max(len(ln) for ln in text.splitlines()) < 200   # no echo of the 40 KB line


@pytest.mark.parametrize("name", ["float", "kernel", "float4", "gl_Position", "a__b", "_Cap",
                                  "sg_x", "u_light", "uniform", "matériau", "x" * 64,
                                  "sample", "half", "constant"])
def test_names_invalid_or_reserved_in_a_target_are_refused(name):
    src = (f"material {name} : skin {{ specular = skin_oily_blinn_phong() }}\n"
           f"scene s {{ use {name} }}\n")
    diags = errors_of(lambda: check_source(src, "n.sg"))
    assert "E-identifier" in codes(diags)
    assert name_problem(name) is not None


def test_target_toml_reserved_words_are_used(monkeypatch):
    from shadergen.target import targets
    t = targets()["glsl"]
    monkeypatch.setitem(t.options, "reserved", ["village"])
    reserved_words.cache_clear()
    try:
        assert name_problem("village") == ("'village' is a reserved word in target glsl",
                                           "it would collide in generated glsl code; e.g. 'village_'")
    finally:
        monkeypatch.undo()
        reserved_words.cache_clear()
    assert name_problem("village") is None


def test_dsl_strings_never_reach_generated_source(tmp_path):
    """A string can only be an import path; as a value it is refused; comments are dropped."""
    from shadergen.pack import build_pack
    from shadergen.plan import make_plan
    evil = 'x); } void evil() { //'
    src = ('/* evil_comment() */\n'
           f'material face : skin {{ specular = skin_oily_blinn_phong(f0: "{evil}") }}\n'
           'scene s { use face }\n')
    (d,) = errors_of(lambda: check_source(src, "inj.sg"))
    assert d.code == "E-type" and "never reach generated code" in d.hint
    lib = tmp_path / 'we"ird.sg'
    lib.write_text("material face : skin { specular = skin_oily_blinn_phong() }\n")
    main_sg = tmp_path / "main.sg"
    main_sg.write_text('// evil_comment(); */ #version 999\nimport "we\\"ird.sg"\n'
                       'scene s { use face } /* evil_comment() */\n')
    pack = build_pack(make_plan(check_file(main_sg).scene(None)))
    assert pack.entries
    for e in pack.entries:
        assert "evil" not in e.source and "we\"ird" not in e.source and "#version 999" not in e.source
        assert re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", e.variant.entry)


def test_pipeline_errors_point_back_at_the_dsl_line(tmp_path):
    """A template that cannot render reports the DSL assignment that asked for it."""
    from shadergen.plan import make_plan
    from shadergen.render import render_variant
    src = "// line 1\nmaterial face : skin {\n  specular = skin_oily_blinn_phong()\n}\n" \
          "scene s { use face }\n"
    v = make_plan(check_source(src, "p.sg").scene(None)).variants[0]
    broken = tmp_path / "templates" / v.technique.name
    shutil.copytree(v.technique.folder, broken)
    (broken / "main.j2").write_text("{{ p.no_such_parameter }}\n")
    import jinja2
    import shadergen.render as render
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(
        [str(tmp_path / "templates"), str(render.targets_root())]),
        undefined=jinja2.StrictUndefined)
    render._env.cache_clear()
    orig = render._env
    try:
        render._env = lambda: env
        v.technique = dataclasses.replace(v.technique, folder=broken)
        with pytest.raises(ShadergenError) as ei:
            render_variant(v)
    finally:
        render._env = orig
    d = ei.value.diagnostics[0]
    assert (d.span.file, d.span.line, d.span.col) == ("p.sg", 3, 3)


# -- CLI -------------------------------------------------------------------------------------
def test_cli_check_json_diagnostics_and_exit_2():
    path = CASES / "errors" / "unknown_names.sg"
    r = CliRunner().invoke(main, ["check", str(path), "--json"])
    assert r.exit_code == 2
    out = json.loads(r.stdout)
    assert out["exit_code"] == 2 and len(out["diagnostics"]) == 6
    d = out["diagnostics"][0]
    assert {"severity", "message", "code", "file", "line", "col"} <= set(d)
    r = CliRunner().invoke(main, ["check", str(path)])
    assert r.exit_code == 2 and "Traceback" not in r.output
    assert r.output.count(": error: ") == 6 and "hint: did you mean" in r.output


def test_cli_check_emit_ir():
    r = CliRunner().invoke(main, ["check", str(ROOT / "examples" / "showcase.sg"), "--emit-ir"])
    assert r.exit_code == 0, r.output
    ir_json = json.loads(r.stdout)
    sc = ir_json["scenes"][0]
    assert sc["name"] == "showcase" and sc["settings"]["precision"] == "high"
    assert sc["materials"][0]["uses"][0]["params"]["intensity"] == \
        {"type": "float", "value": 0.18, "uniform": True}
    r = CliRunner().invoke(main, ["check", str(ROOT / "examples" / "showcase.sg"),
                                  "--emit-ir", "--json"])
    assert json.loads(r.stdout)["ir"] == ir_json


def test_cli_check_warnings_are_shown_with_exit_0(tmp_path):
    f = tmp_path / "w.sg"
    f.write_text("material a : skin { specular = skin_oily_blinn_phong() }\n"
                 "material b : skin { specular = skin_oily_blinn_phong() }\nscene s { use a }\n")
    r = CliRunner().invoke(main, ["check", str(f)])
    assert r.exit_code == 0 and "warning: material 'b' is not used" in r.output


def test_cli_fmt_check_rewrite_and_stdout(tmp_path):
    f = tmp_path / "x.sg"
    messy = ("material   face:skin{specular=skin_oily_blinn_phong(f0:0.0280) // oily\n}"
             "scene s{use face targets glsl}")
    f.write_text(messy)
    r = CliRunner().invoke(main, ["fmt", "--check", str(f)])
    assert r.exit_code == 1 and "+material face : skin {" in r.output
    assert f.read_text() == messy                          # --check changes nothing
    canonical = ("material face : skin {\n  specular = skin_oily_blinn_phong(f0: 0.0280) // oily\n"
                 "}\n\nscene s {\n  use face\n  targets glsl\n}\n")
    r = CliRunner().invoke(main, ["fmt", "--stdout", str(f)])
    assert r.exit_code == 0 and r.stdout == canonical
    r = CliRunner().invoke(main, ["fmt", str(f)])
    assert r.exit_code == 0 and f.read_text() == canonical
    assert CliRunner().invoke(main, ["fmt", "--check", str(f)]).exit_code == 0
    f.write_text("material a : skin {")
    r = CliRunner().invoke(main, ["fmt", str(f)])
    assert r.exit_code == 2 and "unexpected end of file" in r.output


def test_fmt_round_trips_every_example_and_fixture():
    """fmt keeps the meaning (parse(fmt(x)) == parse(x)) and is idempotent on every file."""
    paths = sorted((ROOT / "examples").glob("*.sg")) + sorted(CASES.glob("**/*.sg"))
    for path in paths:
        if path.name.startswith("syntax"):
            continue
        text = path.read_text()
        formatted = format_source(text, str(path))
        assert parse(formatted, str(path)) == parse(text, str(path))
        assert format_source(formatted, str(path)) == formatted


def test_known_models_extend_with_the_catalogue():
    from shadergen.dsl.checker import known_models
    assert set(ir.MODELS) <= set(known_models(CAT))
    cat = dict(CAT)
    cat["x"] = dataclasses.replace(CAT["fake_hair_spec"], name="x", models=("velvet",))
    assert "velvet" in known_models(cat)


# -- docs/dsl.md stays in step ----------------------------------------------------------------
DOC = ROOT / "docs" / "dsl.md"


def test_every_error_code_is_in_the_docs_catalogue():
    used = set()
    for f in list((ROOT / "shadergen" / "dsl").glob("*.py")) + [ROOT / "shadergen" / "render.py",
                                                                ROOT / "shadergen" / "frame.py"]:
        used |= set(re.findall(r'code="([EW]-[a-z-]+)"', f.read_text()))
    catalogue = set(re.findall(r"^\| `([EW]-[a-z-]+)` \|", DOC.read_text(), re.M))
    assert used and used <= catalogue, used - catalogue


def test_every_scene_setting_is_documented():
    from shadergen.dsl.checker import SCENE_SETTINGS
    documented = set(re.findall(r"^\| `([a-z_]+)` \| ", DOC.read_text(), re.M))
    assert set(SCENE_SETTINGS) <= documented


def test_the_docs_example_checks():
    block = re.search(r"```\n(// A village scene.*?)```", DOC.read_text(), re.S).group(1)
    src = "\n".join(ln for ln in block.splitlines() if not ln.startswith("import"))
    sc = check_source(src, "doc.sg").scene("village")
    p = sc.materials[0].uses[0].params
    assert p["f0"].value == 0.028 and p["light_pos"].value == [2.0, 3.0, 4.0]
    assert sc.settings == {"precision": "high", "error_budget": 1e-4}


def test_fmt_layout_of_long_assignments():
    args = ", ".join(f"p{i}: {i}.5" for i in range(20))
    out = format_source(f"material m : skin {{ specular = tech({args}) }}", "f.sg")
    lines = out.splitlines()
    assert lines[1].startswith("  specular = tech(p0: 0.5, ") and lines[1].endswith(",")
    assert lines[2].startswith(" " * len("  specular = tech(") + "p")   # aligned after '('
    assert lines[-2].endswith("19.5)") and all(len(ln) <= 100 for ln in lines)
    slot = "s" * 60                                  # '(' too far right: one per line
    out = format_source(f"material m : skin {{ {slot} = tech({args}) }}", "f.sg").splitlines()
    assert out[1] == f"  {slot} = tech(" and out[2] == "    p0: 0.5," and out[-2] == "  )"


def test_bom_and_crlf_files_are_read_like_any_other():
    src = ("\ufeff// windows\r\nmaterial face : skin {\r\n"
           "  specular = skin_oily_blinn_phong(f0: 3) // x \r\n}\r\nscene s { use face }\r\n")
    (d,) = errors_of(lambda: check_source(src, "w.sg"))
    assert (d.span.line, d.span.col, d.code) == (3, 40, "E-range")
    out = format_source(src, "w.sg")
    assert "\r" not in out and "\ufeff" not in out and "f0: 3) // x\n" in out


def test_misspelt_keywords_get_a_did_you_mean():
    src = "materal a : skin {}\nscene s { use a targts glsl }\nmaterial b : skin { uniorm x : float }\n"
    hints = [d.hint for d in errors_of(lambda: check_source(src, "k.sg"))]
    assert [h.split("?")[0] for h in hints] == ["did you mean 'material'", "did you mean 'targets'",
                                                "did you mean 'uniform'"]


def test_a_bad_declaration_is_reported_once():
    src = ("material m : skin {\n  specular = skin_oily_blinn_phong(intensity: x, f0: x)\n"
           "  const x : float = (1, 2)\n}\nscene s { use m }\n")
    diags = errors_of(lambda: check_source(src, "b.sg"))
    assert [(d.code, d.span.line) for d in diags] == [("E-type", 3)]


def test_errors_are_never_lost_behind_many_warnings():
    """More warnings than the diagnostic cap, then the errors: still exit 2, errors shown."""
    mats = "\n".join(f"material m{i} : skin {{ specular = skin_oily_blinn_phong() }}"
                     for i in range(300))
    src = mats + "\nscene s { use nope }\n"
    with pytest.raises(ShadergenError) as ei:
        check_source(src, "many_warnings.sg")
    assert [d.code for d in ei.value.diagnostics if d.severity == "error"] == ["E-unknown-material"]
    assert "more diagnostic(s) not shown" in ei.value.diagnostics[-1].message
