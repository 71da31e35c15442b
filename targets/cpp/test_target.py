"""The cpp target's own rules: its headers pass the strict check and link into several files,
what it does not emit, swizzle spelling, the runner's conventions, a planted compile error,
water_gerstner against the reference and against the GPU targets, and the tangent basis."""
from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest
from click.testing import CliRunner

from shadergen import api
from shadergen.catalog import techniques
from shadergen.cli import main
from shadergen.dsl import check_file
from shadergen.pack import build_pack
from shadergen.plan import make_plan
from shadergen.render import render_source
from shadergen.runners import CompileError
from shadergen.strict import check_source
from shadergen.target import targets
from shadergen.testing import (EXAMPLES, assert_conventions, convention_request,
                               planted_strict_failure, runner_for, strict_or_skip)


def _cpp():
    return targets()["cpp"]


def _water_entries():
    pack = build_pack(make_plan(check_file(EXAMPLES / "water.sg").scene(None)))
    return [e for e in pack.entries if e.variant.target.name == "cpp"]


def test_water_headers_pass_the_strict_check():
    entries = _water_entries()
    assert {e.variant.material for e in entries} == {"ocean_waves", "ocean_swell", "lake_waves"}
    for e in entries:
        r = strict_or_skip(check_source, _cpp(), e.source, e.variant.file, "cpu")
        assert r.ok, str(r)


def test_two_headers_link_into_two_files_of_one_program(tmp_path):
    """Inline helpers, one prelude per translation unit: a game includes headers anywhere."""
    from shadergen.targets.cpp.compiler import compile_files
    runner = runner_for("cpp")
    entries = _water_entries()
    files = {f"{e.variant.material}.hpp": e.source for e in entries}
    # each header's namespace is its program's entry less sg_ (named by program)
    ocean = next("sg::" + e.variant.entry[3:] for e in entries
                 if e.variant.material == "ocean_waves")
    both = '#include "ocean_waves.hpp"\n#include "lake_waves.hpp"\n'
    files["a.cpp"] = both + "float a() { sg::vec4 g(1.0f, 2.0f, 5.0f, 1.0f); " \
        f"return {ocean}::at(g, {{1.7f}}).position.z; }}\n"
    files["b.cpp"] = both + "float a();\nint main() { sg::vec4 g(1.0f, 2.0f, 5.0f, 1.0f); " \
        f"return a() == {ocean}::at(g, {{1.7f}}).position.z ? 0 : 1; }}\n"
    ok, log = compile_files(runner.cmd, files, ["-std=c++17", "a.cpp", "b.cpp", "-o",
                                                str(tmp_path / "prog")])
    assert ok, log
    assert subprocess.run([str(tmp_path / "prog")]).returncode == 0


def test_a_technique_without_a_cpu_form_is_not_emitted_for_cpp():
    plan = make_plan(check_file(EXAMPLES / "water.sg").scene(None))
    cpp = {v.technique.name for v in plan.variants if v.target.name == "cpp"}
    assert cpp == {"water_gerstner"}
    gpu = {v.technique.name for v in plan.variants if v.target.name == "glsl"}
    assert "water_surface" in gpu
    (note,) = [n for n in plan.notes if "cpp has no form of" in n]
    assert "water_surface" in note and "water_gerstner" not in note
    r = CliRunner().invoke(main, ["list", "--json"])
    by_name = {t["name"]: t["targets"] for t in json.loads(r.output)}
    assert "cpp" in by_name["water_gerstner"] and "cpp" not in by_name["water_surface"]
    assert "glsl" in by_name["water_surface"]
    text = CliRunner().invoke(main, ["list"]).output
    assert "    targets: cpp, glsl, glsl_es, opencl" in text
    with pytest.raises(Exception, match="has no form of water_surface"):
        api.run_technique("water_surface", backend="cpp")
    assert all(v.target.name != "cpp" for t in techniques() if t != "water_gerstner"
               for v in __import__("shadergen.strict", fromlist=["x"]).catalog_variants(
                   techniques()[t]))


def test_swizzles_become_member_calls_outside_comments():
    t = _cpp()
    assert t.swizzle_calls("a.xy + f(b).rgb + c[1].a; // e.g. v.xy") == \
        "a.xy() + f(b).xyz() + c[1].w; // e.g. v.xy"
    assert t.swizzle_calls("s.position + p.x + q.xy() + 1.0f") == \
        "s.position + p.x + q.xy() + 1.0f"
    assert targets()["glsl"].swizzle_calls("a.xy") == "a.xy"          # only where declared


def test_the_runner_follows_the_conventions():
    runner = runner_for("cpp")
    body = ("sg_out_a = fetch(inp, sg_pixel) * u_gain;\n"
            "sg_out_b = sample_linear(lin, (to_vec2(sg_pixel) + vec2(1.0, 0.5)) / "
            "to_vec2(sg_size));\n"
            "sg_out_c = vec4(fetch(inp, sg_pixel + ivec2(3, 0)).x, float(sg_pixel.x), "
            "float(sg_pixel.y), 1.0);")
    src = render_source(_cpp(), body, "k", textures=["inp", "lin"],
                        uniforms=[("u_gain", "float")], outputs=["a", "b", "c"])
    req = convention_request(src)
    out = runner.run(req)
    assert_conventions(out, req)
    assert runner.subtexel_bits() is None          # float weights: the exact filter


def test_a_planted_error_shows_the_compiler_s_message():
    runner = runner_for("cpp")
    src = render_source(_cpp(), "sg_out_r = vec4(undeclared_thing, 0.0, 0.0, 1.0);", "sg_x",
                        textures=["t"], outputs=["r"])
    req = convention_request(src)
    req.entry, req.outputs, req.uniforms = "sg_x", ["r"], {}
    req.textures = {"t": req.textures["inp"]}
    with pytest.raises(CompileError) as e:
        runner.run(req)
    assert "undeclared_thing" in str(e.value) and "error" in str(e.value)
    assert any("undeclared_thing" in line for line in e.value.head())
    log = planted_strict_failure("cpp", "sg_out_out = vec4(undeclared_thing);")
    assert "undeclared_thing" in log


@pytest.mark.parametrize("exact", [False, True])
def test_water_gerstner_validates_against_the_reference(exact):
    runner_for("cpp")
    case = api.validate_technique("water_gerstner", {"exact_normal": exact}, backends=["cpp"],
                                  size=(96, 64))
    (b,) = case.backends
    assert b.status == "ok", (b.reason, {k: m.max_abs for k, m in b.metrics.items()})


def test_physics_and_rendering_agree_on_where_the_surface_is():
    """cpp against glsl and opencl on the same 128x128 grid: within the cross tolerance."""
    runner_for("cpp")
    names = [n for n in ("glsl", "opencl") if _can(n)]
    if not names:
        pytest.skip("no GPU-language backend can start here")
    case = api.validate_technique("water_gerstner", {"exact_normal": True},
                                  backends=["cpp", *names], size=(128, 128))
    assert all(b.status == "ok" for b in case.backends), [(b.target, b.reason)
                                                         for b in case.backends]
    for n in names:
        for o in ("position", "normal"):
            m = case.cross[f"cpp~{n}:{o}"]
            assert m.ok and m.max_abs < 1e-5, (n, o, m.max_abs)


def _can(name):
    from shadergen.runners import can_start
    return can_start(targets()[name].runner)


def test_the_tangent_basis_is_the_exact_normal_s_and_the_surface_s_slope(tmp_path):
    """basis_at's dP/dx, dP/dy: the central differences of at()'s positions, their cross
    product the exact normal (on a material whose own normal is eq. 12's)."""
    from shadergen.targets.cpp.compiler import compile_files
    runner = runner_for("cpp")
    (lake,) = [e for e in _water_entries() if e.variant.material == "lake_waves"]
    main_cpp = """#include <cstdio>
#include "lake.hpp"
namespace w = SG_LAKE;
int main() {
    w::Uniforms u{1.7f};
    const float h = 1e-2f;
    for (int i = 0; i < 5; ++i) {
        sg::vec4 g(-3.0f + 1.3f * float(i), 0.7f * float(i), 10.0f, 1.0f);
        w::Basis b = w::basis_at(g, u);
        sg::vec4 dx = (w::at(g + sg::vec4(h, 0, 0, 0), u).position
                       - w::at(g - sg::vec4(h, 0, 0, 0), u).position) / (2.0f * h);
        sg::vec4 dy = (w::at(g + sg::vec4(0, h, 0, 0), u).position
                       - w::at(g - sg::vec4(0, h, 0, 0), u).position) / (2.0f * h);
        sg::vec3 n = sg::normalize(sg::cross(b.dPdx, b.dPdy));
        std::printf("%g %g %g\\n", sg::length(b.dPdx - sg::vec3(dx)),
                    sg::length(b.dPdy - sg::vec3(dy)), sg::length(n - b.normal));
    }
}
"""
    main_cpp = main_cpp.replace("sg::vec4(h, 0, 0, 0)", "sg::vec4(h, 0.0f, 0.0f, 0.0f)")
    main_cpp = main_cpp.replace("sg::vec4(0, h, 0, 0)", "sg::vec4(0.0f, h, 0.0f, 0.0f)")
    exe = tmp_path / "basis"
    ok, log = compile_files(runner.cmd, {"lake.hpp": lake.source, "main.cpp": main_cpp},
                            ["-std=c++17", f"-DSG_LAKE=sg::{lake.variant.entry[3:]}",  # by program
                             "main.cpp", "-o", str(exe)])
    assert ok, log
    rows = np.loadtxt(subprocess.run([str(exe)], capture_output=True, text=True,
                                     check=True).stdout.splitlines())
    # central differences over 2 h = 0.02 m: (w h)^2 / 6 relative plus float32 positions
    # (~1e-6 m / 0.02 m); a wrong basis is off by its slope
    assert rows[:, :2].max() < 2e-3 and rows[:, 2].max() < 1e-6, rows
