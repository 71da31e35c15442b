"""The opencl runner: kernels through pyopencl, following the runner conventions
(shadergen.testing.convention_request); platforms and devices chosen by spec."""
from __future__ import annotations

import pytest

from shadergen.runners import BackendUnavailable, get_runner
from shadergen.runners.base import CompileError
from shadergen.testing import assert_conventions, convention_request, runner_for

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


def test_kernels_follow_the_same_conventions():
    req = convention_request(CL)
    assert_conventions(runner_for("opencl").run(req), req)


def test_bad_source_is_a_compile_error_with_the_log():
    runner = runner_for("opencl")
    with pytest.raises(CompileError) as e:
        runner.run(convention_request(CL.replace("a[i] =", "a[i] = nope +")))
    assert str(e.value)


def test_a_device_that_does_not_exist_is_unavailable_with_its_reason():
    runner_for("opencl")
    with pytest.raises(BackendUnavailable, match="no OpenCL platform matches --device"):
        get_runner("opencl", "no-such-platform")
    with pytest.raises(BackendUnavailable, match="has no device 99"):
        get_runner("opencl", "pocl:99")


def test_pocl_short_name_selects_the_default_platform():
    runner_for("opencl")
    assert "Portable Computing Language" in get_runner("opencl").describe()
    assert get_runner("opencl", "pocl:0").describe() == get_runner("opencl").describe()
