"""Runners: one interface, identical conventions on the GLSL fragment path, the GLSL compute
path and OpenCL (texel centres, origin row 0 = pixel y 0, clamp to edge, linear filtering),
and devices chosen by spec or environment variable."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen.testing import require_runner
from shadergen.runners import BackendUnavailable, RunRequest, get_runner, parse_device
from shadergen.runners.base import CompileError
from shadergen.runners.glsl import compute_local_size

W, H = 13, 7            # odd, not square, not a multiple of the work-group size

# out.a = texel at the pixel, out.b = bilinear sample half a texel right of the pixel centre
# (weights 0.5/0.5 between x and x+1, clamped at the right edge), out.c = nearest texel at
# x + 3 (clamped: out of range at the right), and pixel coordinates.
FRAG = """#version 450 core
uniform sampler2D inp;
uniform sampler2D lin;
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
uniform sampler2D inp;
uniform sampler2D lin;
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
CL = """
__constant sampler_t nearest = CLK_NORMALIZED_COORDS_FALSE | CLK_ADDRESS_CLAMP_TO_EDGE
                               | CLK_FILTER_NEAREST;
__constant sampler_t linear = CLK_NORMALIZED_COORDS_TRUE | CLK_ADDRESS_CLAMP_TO_EDGE
                              | CLK_FILTER_LINEAR;
__kernel void k(read_only image2d_t inp, read_only image2d_t lin, const float u_gain,
                __global float4 *a, __global float4 *b, __global float4 *c, const int2 size) {
    int2 p = (int2)(get_global_id(0), get_global_id(1));
    if (p.x >= size.x || p.y >= size.y) return;
    int i = p.y * size.x + p.x;
    float2 uv = (convert_float2(p) + (float2)(1.0f, 0.5f)) / convert_float2(size);
    a[i] = read_imagef(inp, nearest, p) * u_gain;
    b[i] = read_imagef(lin, linear, uv);
    c[i] = (float4)(read_imagef(inp, nearest, p + (int2)(3, 0)).x, (float)p.x, (float)p.y, 1.0f);
}
"""


def _request(source: str, stage: str = "") -> RunRequest:
    rng = np.random.default_rng(7)
    inp = rng.uniform(0, 1, (H, W, 4)).astype(np.float32)
    lin = np.round(rng.uniform(0, 1, (H, W, 4)) * 64).astype(np.float32) / 64  # exact halves
    return RunRequest(source=source, entry="k", size=(W, H), textures={"inp": inp, "lin": lin},
                      filters={"inp": "nearest", "lin": "linear"},
                      uniforms={"u_gain": ("float", 2.0)}, outputs=["a", "b", "c"],
                      stage=stage)


def _expected(req: RunRequest) -> dict:
    inp, lin = req.textures["inp"], req.textures["lin"]
    xs = np.arange(W)
    right = np.minimum(xs + 1, W - 1)
    ys, xx = np.mgrid[0:H, 0:W]
    return {"a": inp * 2.0, "b": 0.5 * (lin + lin[:, right]),
            "c": np.stack([inp[:, np.minimum(xs + 3, W - 1), 0], xx, ys, np.ones_like(xx)], -1)}


@pytest.mark.parametrize("backend,source,stage", [("glsl", FRAG, ""), ("glsl", COMP, ""),
                                                  ("glsl", COMP, "comp"), ("opencl", CL, "")],
                         ids=["glsl-frag", "glsl-compute-detected", "glsl-compute-declared",
                              "opencl"])
def test_every_path_follows_the_same_conventions(backend, source, stage):
    runner = require_runner(backend)
    req = _request(source, stage)
    out = runner.run(req)
    exp = _expected(req)
    for o in "abc":
        assert out[o].shape == (H, W, 4) and out[o].dtype == np.float32
        # nearest and coordinates are exact; bilinear weights are 8-bit fixed point on some
        # hardware (1/256), exact on llvmpipe/PoCL at a half-texel
        np.testing.assert_allclose(out[o], exp[o], atol=1 / 256 if o == "b" else 0, err_msg=o)


def test_compute_and_fragment_paths_agree_bit_for_bit():
    runner = require_runner("glsl")
    f, c = runner.run(_request(FRAG)), runner.run(_request(COMP))
    for o in "abc":
        assert np.array_equal(f[o], c[o]), o


def test_compute_stage_is_detected_from_the_source():
    assert compute_local_size(COMP) == (8, 4, 1)
    assert compute_local_size(FRAG) is None
    assert compute_local_size("// layout(local_size_x = 8) in;\nvoid main(){}") is None


def test_compute_stage_without_a_work_group_size_is_a_compile_error():
    runner = require_runner("glsl")
    with pytest.raises(CompileError, match="local_size"):
        runner.run(_request(FRAG, stage="comp"))


def test_compute_output_without_an_image_is_a_compile_error():
    runner = require_runner("glsl")
    req = _request(COMP)
    req.outputs = ["a", "b", "missing"]
    with pytest.raises(CompileError, match="sg_img_missing"):
        runner.run(req)


@pytest.mark.parametrize("backend,source", [("glsl", FRAG.replace("u_gain;", "u_gain")),
                                            ("opencl", CL.replace("a[i] =", "a[i] = nope +"))])
def test_bad_source_is_a_compile_error_with_the_log(backend, source):
    runner = require_runner(backend)
    with pytest.raises(CompileError) as e:
        runner.run(_request(source))
    assert str(e.value)


def test_device_specs_parse():
    assert parse_device(None) == (None, None)
    assert parse_device("egl:1") == ("egl", 1)
    assert parse_device(":2") == (None, 2)
    assert parse_device("3") == (None, 3)
    assert parse_device("pocl") == ("pocl", None)
    with pytest.raises(BackendUnavailable):
        parse_device("pocl:x")


def test_a_device_that_does_not_exist_is_unavailable_with_its_reason():
    require_runner("opencl")
    with pytest.raises(BackendUnavailable, match="no OpenCL platform matches --device"):
        get_runner("opencl", "no-such-platform")
    with pytest.raises(BackendUnavailable, match="has no device 99"):
        get_runner("opencl", "pocl:99")
    require_runner("glsl")
    with pytest.raises(BackendUnavailable, match="no OpenGL 4.5 context"):
        get_runner("glsl", "no-such-gl-backend")


def test_pocl_short_name_selects_the_default_platform():
    require_runner("opencl")
    assert "Portable Computing Language" in get_runner("opencl").describe()
    assert get_runner("opencl", "pocl:0").describe() == get_runner("opencl").describe()


def test_unknown_runtime_is_unavailable_not_a_crash():
    with pytest.raises(BackendUnavailable, match="no runtime"):
        get_runner("metal")


def test_a_second_gl_context_does_not_capture_the_first_runner_s_calls():
    from shadergen.runners.glsl import GLSLRunner
    first = require_runner("glsl")
    before = first.run(_request(FRAG))
    second = GLSLRunner()                 # creating a context makes it current
    second.run(_request(COMP))
    after = first.run(_request(FRAG))
    for o in "abc":
        assert np.array_equal(before[o], after[o]), o
