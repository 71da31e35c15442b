"""The glsl_es target: glsl's declaration and templates with its own version line,
precisions and runner; its sources pass glslang's ES front end, which is stricter than
desktop GLSL's, and compute what glsl's do on the same driver."""
from __future__ import annotations

import pytest
from click.testing import CliRunner

from shadergen import parity
from shadergen.cli import main
from shadergen.render import render_source
from shadergen.strict import check_pack_folder, check_source
from shadergen.target import targets
from shadergen.testing import EXAMPLES, planted_strict_failure, runner_for, strict_or_skip


def test_glsl_es_derives_from_glsl_and_holds_only_its_differences():
    es, gl = targets()["glsl_es"], targets()["glsl"]
    assert es.inherit == "glsl" and es.lineage == (es.folder, gl.folder)
    assert es.stages == gl.stages == ["frag", "comp", "raster", "vert"] and es.stage_for("comp") == "comp"
    assert es.types == gl.types and es.options["glslang"] == gl.options["glslang"]
    assert es.options["precision_spec"] == "glsl"          # GLSL ES 3.10 s4.5.1 highp
    assert es.options["reserved"] == gl.options["reserved"]
    assert es.runner == "glsl_es" != gl.runner
    assert es.prelude_path == gl.prelude_path            # no prelude of its own
    assert es.module("strict") == gl.module("strict")   # glslang reads the #version line
    for stage in es.stages:
        src = render_source(es, "", "e", stage=stage)
        assert src.startswith("#version 310 es\n") and "precision highp float;" in src
        assert es.entry_path_for(stage).parent == es.folder


def test_showcase_glsl_es_pass_is_accepted_by_glslang(tmp_path):
    """Must show: the example scene's GLSL ES pack, no technique template changed."""
    r = CliRunner().invoke(main, ["build", str(EXAMPLES / "showcase.sg"), "--target", "glsl_es",
                                  "--out", str(tmp_path)], catch_exceptions=False)
    assert r.exit_code == 0, r.output
    results = strict_or_skip(check_pack_folder, tmp_path / "showcase")
    assert results and {x.target for x in results} == {"glsl_es"}
    assert all(x.ok for x in results), "\n".join(map(str, results))
    src = next((tmp_path / "showcase").rglob("*.es.frag")).read_text()
    assert src.startswith("#version 310 es\n") and "precision highp float;" in src


def test_es_rejects_the_implicit_int_to_float_that_desktop_glsl_accepts():
    body = "sg_out_out = vec4(0.375 / sg_size.x);"
    log = planted_strict_failure("glsl_es", body)
    assert "int" in log
    t = targets()["glsl"]
    assert strict_or_skip(check_source, t, render_source(t, body, "e", outputs=["out"]), "x").ok


def test_glsl_es_matches_desktop_glsl_on_the_same_driver():
    runner_for("glsl"), runner_for("glsl_es")
    rows, devices = parity.run_suite(["glsl", "glsl_es"])
    assert {r.builtin.name for r in rows} == set(parity.BY_NAME)
    for r in rows:
        assert r.max_ulp["glsl_es"] == r.max_ulp["glsl"], r.builtin.name


@pytest.mark.parametrize("stage", ["frag", "comp"])
def test_es_sources_declare_highp_where_es_has_no_default(stage):
    src = render_source(targets()["glsl_es"], "", "e", textures=["t"], outputs=["o"],
                        stage=stage)
    assert "layout(binding = 0) uniform highp sampler2D t;" in src
    assert ("highp vec4 sg_frag_o" in src) if stage == "frag" else ("highp image2D" in src)
