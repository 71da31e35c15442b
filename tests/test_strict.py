"""Strict checks of every generated file, through each target's checker (targets/<t>/strict.py:
glslangValidator for GLSL 4.50 and GLSL ES 3.10 per stage, a PoCL build with -Werror plus
clang and the double-literal scan for OpenCL C 1.2). Each target's own rejections (planted
errors) are tested in its folder.

Parametrized over the catalogue, so a technique is checked the moment its folder exists."""
from __future__ import annotations

import dataclasses

import pytest
from click.testing import CliRunner

from shadergen.testing import EXAMPLES, every_target, strict_or_skip as strict
from shadergen.catalog import techniques
from shadergen.cli import main
from shadergen.dsl import check_file
from shadergen.render import render_source
from shadergen.strict import (StrictResult, ToolMissing, catalog_variants, check_pack_folder,
                              check_source, check_stage, check_variant, checker)
from shadergen.target import targets

CASES = [(tech, v.target.name, bool(v.uniforms), i)
         for tech in sorted(techniques())
         for i, v in enumerate(catalog_variants(techniques()[tech]))]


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
    # a bool parameter is the language's bool, or an int where it has none in kernel args
    body = ("vec4 a = fetch(tex, sg_pixel);\n"
            "if (a.w < 0.0) { SG_KILL; }\n"
            "float k = (u_bool != " + ("false" if t.types["bool"] == "bool" else "0") +
            ") ? u_float : float(u_int);\n"
            "sg_out_out = vec4(ddx(tex, sg_pixel).x + k + u_vec2.x + u_color.y + u_vec3.z"
            " + u_vec4.w, sg_uv, float(imod(sg_pixel.x, 3)));")
    r = strict(check_stage, t, body, stage, ["tex"], ("out",), uniforms)
    assert r.ok, str(r)


@pytest.mark.parametrize("target", every_target())
def test_every_target_has_a_strict_checker_in_its_folder_or_its_parent_s(target):
    t = targets()[target]
    module = t.module("strict")
    assert module and module.startswith("shadergen.targets.")
    assert module.split(".")[2] in [f.name for f in t.lineage]
    assert callable(checker(t))


def test_a_target_without_a_checker_is_a_tool_missing_not_a_crash(tmp_path):
    t = dataclasses.replace(targets()[every_target()[0]], name="bare", folder=tmp_path,
                            folders=(tmp_path,))
    with pytest.raises(ToolMissing, match="no strict checker"):
        check_source(t, "", "x")


def test_the_driver_calls_the_target_s_check_and_reports_its_verdict(monkeypatch):
    name = every_target()[0]
    module = __import__(targets()[name].module("strict"), fromlist=["check"])
    seen = []
    monkeypatch.setattr(module, "check",
                        lambda t, source, stage=None: (seen.append((t.name, stage)) or
                                                       (False, "planted log")))
    r = check_source(targets()[name], "src", "what", "comp")
    assert r == StrictResult(name, "what", False, "planted log") and seen == [(name, "comp")]


@pytest.mark.slow   # ~30 s: every program of the showcase through every strict front end
def test_the_whole_showcase_pack_passes(tmp_path):
    r = CliRunner().invoke(main, ["build", str(EXAMPLES / "showcase.sg"), "--out",
                                  str(tmp_path)], catch_exceptions=False)
    assert r.exit_code == 0, r.output
    results = strict(check_pack_folder, tmp_path / "showcase")
    assert {x.target for x in results} == set(check_file(EXAMPLES / "showcase.sg").scene(None)
                                               .targets)
    assert all(x.ok for x in results), "\n".join(map(str, results))


def test_a_compute_technique_is_checked_as_a_compute_shader():
    tech = dataclasses.replace(techniques()["skin_oily_blinn_phong"], stage="comp")
    for v in catalog_variants(tech):
        r = strict(check_variant, v)
        assert r.ok, str(r)
        t = v.target
        assert t.stage_for("comp") == ("comp" if "comp" in t.stages else t.stage)
        if "comp" in t.stages:
            src = render_source(t, "", "e", stage="comp")
            assert src == render_source(t, "", "e", stage=t.stage_for(tech.stage))
