"""Strict checks of every generated file: glslangValidator for GLSL 4.50 and GLSL ES 3.10
(per stage), a PoCL build with -Werror for OpenCL C 1.2 plus the double-literal scan.

Parametrized over the catalogue, so a technique is checked the moment its folder exists."""
from __future__ import annotations

import pytest
from click.testing import CliRunner

from shadergen.testing import EXAMPLES
from shadergen.catalog import techniques
from shadergen.cli import main
from shadergen.render import render_source
from shadergen.strict import (ToolMissing, catalog_variants, check_pack_folder, check_source,
                              check_stage, check_variant)
from shadergen.target import targets

CASES = [(tech, v.target.name, bool(v.uniforms), i)
         for tech in sorted(techniques())
         for i, v in enumerate(catalog_variants(techniques()[tech]))]


def strict(fn, *args):
    """Run a strict check, skipping (with the reason) when its tool is missing here."""
    try:
        return fn(*args)
    except ToolMissing as e:
        pytest.skip(str(e))


@pytest.mark.parametrize("tech,target,uniforms,i", CASES,
                         ids=[f"{c[0]}-{c[1]}-{'uniforms' if c[2] else 'folded'}" for c in CASES])
def test_every_generated_file_passes_its_strict_check(tech, target, uniforms, i):
    v = catalog_variants(techniques()[tech])[i]
    r = strict(check_variant, v)
    assert r.ok, str(r)


@pytest.mark.parametrize("target,stage", [(t.name, s) for t in targets().values()
                                          for s in t.stages])
def test_every_entry_point_stage_and_uniform_type_passes(target, stage):
    t = targets()[target]
    uniforms = [(f"u_{ty}", ty) for ty in sorted(t.types)]       # every parameter type
    body = ("vec4 a = fetch(tex, sg_pixel);\n"
            "if (a.w < 0.0) { SG_KILL; }\n"
            "float k = (u_bool != " + ("false" if t.options["strict"] == "glslang" else "0") +
            ") ? u_float : float(u_int);\n"
            "sg_out_out = vec4(ddx(tex, sg_pixel).x + k + u_vec2.x + u_color.y + u_vec3.z"
            " + u_vec4.w, sg_uv, float(imod(sg_pixel.x, 3)));")
    r = strict(check_stage, t, body, stage, ["tex"], ("out",), uniforms)
    assert r.ok, str(r)


def test_showcase_glsl_es_pass_is_accepted_by_glslang(tmp_path):
    """Must show: the example scene's GLSL ES pack, no technique template changed."""
    r = CliRunner().invoke(main, ["build", str(EXAMPLES / "showcase.sg"), "--target", "glsl_es",
                                  "--out", str(tmp_path)], catch_exceptions=False)
    assert r.exit_code == 0, r.output
    results = strict(check_pack_folder, tmp_path / "showcase")
    assert results and {x.target for x in results} == {"glsl_es"}
    assert all(x.ok for x in results), "\n".join(map(str, results))
    src = next((tmp_path / "showcase").rglob("*.es.frag")).read_text()
    assert src.startswith("#version 310 es\n") and "precision highp float;" in src


def test_the_whole_showcase_pack_passes(tmp_path):
    r = CliRunner().invoke(main, ["build", str(EXAMPLES / "showcase.sg"), "--out",
                                  str(tmp_path)], catch_exceptions=False)
    assert r.exit_code == 0, r.output
    results = strict(check_pack_folder, tmp_path / "showcase")
    assert {x.target for x in results} >= {"glsl", "glsl_es", "opencl"}
    assert all(x.ok for x in results), "\n".join(map(str, results))


def _fails(target, body, functions=""):
    t = targets()[target]
    src = render_source(t, body, "sg_planted", textures=["tex"], outputs=["out"],
                        functions=functions)
    r = strict(check_source, t, src, "planted")
    assert not r.ok, f"planted error passed {target}'s strict check"
    return r.log


def test_es_rejects_the_implicit_int_to_float_that_desktop_glsl_accepts():
    body = "sg_out_out = vec4(0.375 / sg_size.x);"
    log = _fails("glsl_es", body)
    assert "int" in log
    t = targets()["glsl"]
    assert strict(check_source, t, render_source(t, body, "e", outputs=["out"]), "x").ok


def test_opencl_rejects_double_arithmetic_the_compiler_would_accept():
    # finish() suffixes literals, so plant a `double` type and a literal it cannot see
    assert "double" in _fails("opencl", "double d = 2.0f;\nsg_out_out = vec4((float)d);")
    t = targets()["opencl"]
    src = render_source(t, "sg_out_out = vec4(1.0f);", "e", outputs=["out"]) \
        .replace("((float4)(1.0f))", "((float4)(1.0))")
    r = strict(check_source, t, src, "planted")
    assert not r.ok and "unsuffixed literal `1.0`" in r.log


def test_opencl_warnings_are_errors():
    log = _fails("opencl", "int unused_but_truncated = 1.5f;\nsg_out_out = vec4(0.0);")
    assert "error" in log.lower()


def test_glsl_rejects_a_vector_condition_in_the_ternary():
    # C allows `vec ? a : b` (per component); GLSL does not: the dialect uses select().
    _fails("glsl", "vec4 a = fetch(tex, sg_pixel);\n"
                   "sg_out_out = lessThan(a, vec4(0.5)) ? a : vec4(1.0);")


def test_a_compute_technique_is_checked_as_a_compute_shader():
    import dataclasses
    tech = dataclasses.replace(techniques()["skin_oily_blinn_phong"], stage="comp")
    for v in catalog_variants(tech):
        r = strict(check_variant, v)
        assert r.ok, str(r)
        if v.target.name == "glsl":
            assert "local_size_x" in render_source(v.target, "", "e", stage="comp")
    assert targets()["glsl"].stage_for("comp") == "comp"
    assert targets()["glsl_es"].stage_for("comp") == "comp"
    assert targets()["opencl"].stage_for("comp") == "kernel"
