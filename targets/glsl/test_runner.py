"""The glsl runner: fragment and compute passes on one OpenGL 4.5 context, both following the
runner conventions (shadergen.testing.convention_request), and bit-identical to each other."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen.runners import BackendUnavailable, get_runner
from shadergen.runners.base import CompileError
from shadergen.targets.glsl.runner import GLSLRunner, compute_local_size
from shadergen.testing import assert_conventions, convention_request, runner_for

FRAG = """#version 450 core
layout(binding = 0) uniform sampler2D inp;
layout(binding = 1) uniform sampler2D lin;
uniform float u_gain;
uniform ivec2 sg_size;
layout(location = 0) out vec4 sg_frag_a;
layout(location = 1) out vec4 sg_frag_b;
layout(location = 2) out vec4 sg_frag_c;
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec2 uv = (vec2(p) + vec2(1.0, 0.5)) / vec2(sg_size);
    sg_frag_a = texelFetch(inp, p, 0) * u_gain;
    sg_frag_b = texture(lin, uv);
    sg_frag_c = vec4(texelFetch(inp, clamp(p + ivec2(3, 0), ivec2(0), sg_size - 1), 0).x,
                     float(p.x), float(p.y), 1.0);
}
"""
COMP = """#version 450 core
layout(local_size_x = 8, local_size_y = 4) in;
layout(binding = 0) uniform sampler2D inp;
layout(binding = 1) uniform sampler2D lin;
uniform float u_gain;
uniform ivec2 sg_size;
layout(rgba32f) writeonly uniform image2D sg_img_a;
layout(rgba32f) writeonly uniform image2D sg_img_b;
layout(rgba32f) writeonly uniform image2D sg_img_c;
void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= sg_size.x || p.y >= sg_size.y) return;
    vec2 uv = (vec2(p) + vec2(1.0, 0.5)) / vec2(sg_size);
    imageStore(sg_img_a, p, texelFetch(inp, p, 0) * u_gain);
    imageStore(sg_img_b, p, textureLod(lin, uv, 0.0));
    ivec2 q = clamp(p + ivec2(3, 0), ivec2(0), sg_size - 1);
    imageStore(sg_img_c, p, vec4(texelFetch(inp, q, 0).x, float(p.x), float(p.y), 1.0));
}
"""


@pytest.mark.parametrize("source,stage", [(FRAG, ""), (COMP, ""), (COMP, "comp")],
                         ids=["frag", "compute-detected", "compute-declared"])
def test_every_path_follows_the_same_conventions(source, stage):
    req = convention_request(source, stage)
    assert_conventions(runner_for("glsl").run(req), req)


def test_compute_and_fragment_paths_agree_bit_for_bit():
    runner = runner_for("glsl")
    f, c = runner.run(convention_request(FRAG)), runner.run(convention_request(COMP))
    for o in "abc":
        assert np.array_equal(f[o], c[o]), o


def test_compute_stage_is_detected_from_the_source():
    assert compute_local_size(COMP) == (8, 4, 1)
    assert compute_local_size(FRAG) is None
    assert compute_local_size("// layout(local_size_x = 8) in;\nvoid main(){}") is None


def test_compute_stage_without_a_work_group_size_is_a_compile_error():
    runner = runner_for("glsl")
    with pytest.raises(CompileError, match="local_size"):
        runner.run(convention_request(FRAG, stage="comp"))


def test_compute_output_without_an_image_is_a_compile_error():
    runner = runner_for("glsl")
    req = convention_request(COMP)
    req.outputs = ["a", "b", "missing"]
    with pytest.raises(CompileError, match="sg_img_missing"):
        runner.run(req)


def test_bad_source_is_a_compile_error_with_the_log():
    runner = runner_for("glsl")
    with pytest.raises(CompileError) as e:
        runner.run(convention_request(FRAG.replace("u_gain;", "u_gain")))
    assert str(e.value)


def test_a_gl_backend_that_does_not_exist_is_unavailable_with_its_reason():
    runner_for("glsl")
    with pytest.raises(BackendUnavailable, match="no OpenGL 4.5 context"):
        get_runner("glsl", "no-such-gl-backend")


def test_a_second_gl_context_does_not_capture_the_first_runner_s_calls():
    first = runner_for("glsl")
    before = first.run(convention_request(FRAG))
    second = GLSLRunner()                 # creating a context makes it current
    second.run(convention_request(COMP))
    after = first.run(convention_request(FRAG))
    for o in "abc":
        assert np.array_equal(before[o], after[o]), o
