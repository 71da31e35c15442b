"""refraction_masked (catalogue section 3, seed slides 27-28): refraction masking rejects
foreground pixels; the optics and the scene's camera it relies on; the full-precision bilinear
filtering the glass tolerances assume."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen.testing import require_runner
from shadergen import api
from shadergen.inputs.glass_scene import TAN_HALF_FOV_Y, camera_rays
from shadergen.reference import dot, normalize, texture
from shadergen.reference.backbuffer import Surface, project
from shadergen.reference.optics import reflect, refract
from shadergen.target import targets


def _plane(w: int, h: int, depth: float, proj=(2.0, 2.0)) -> np.ndarray:
    """View-space points at `depth` on each pixel-centre ray of a (P00, P11) perspective."""
    uv = texture.pixel_uv(h, w)
    xy = (2.0 * uv - 1.0) * depth / np.asarray(proj)
    return np.concatenate([xy, np.full((h, w, 1), -depth), np.ones((h, w, 1))], -1)


def _masking_inputs(fg_depth: float):
    """Left third of the back buffer: a red object at fg_depth; elsewhere blue background at
    10 m. The glass (a plane at 5 m, normals tilted towards +x so refraction looks left) covers
    the right two thirds."""
    w, h = 96, 48
    u = texture.pixel_uv(h, w)[..., 0]
    left = u < 1.0 / 3.0
    bb = np.zeros((h, w, 4))
    bb[..., :3] = np.where(left[..., None], [0.9, 0.05, 0.05], [0.1, 0.2, 0.8])
    bb[..., 3] = np.where(left, fg_depth, 10.0)
    n = np.zeros((h, w, 4))
    n[..., :3] = np.array([0.6, 0.0, 1.0]) / np.hypot(0.6, 1.0)
    n[..., 3] = (~left).astype(float)
    return {"normal": n, "position": _plane(w, h, 5.0), "backbuffer": bb}


@pytest.mark.parametrize("backend", sorted(targets()))
def test_refraction_masking_rejects_foreground_pixels(backend):
    require_runner(targets()[backend].runner)
    params = {"ior": 1.5, "ray_length": 3.0, "mask_softness": 0.25, "tint": [1.0, 1.0, 1.0]}
    inputs = _masking_inputs(fg_depth=1.0)
    out = api.run_technique("refraction_masked", inputs, params, backend)["color"]
    # Which glass pixels' refracted lookups land well inside the red foreground (float64).
    s = Surface(api.prepare_inputs("refraction_masked", inputs)[0])
    uv = project(s.p + 3.0 * refract(s.i, s.n, 1 / 1.5), (2.0, 2.0))
    pulls_foreground = s.covered & (uv[..., 0] < 1.0 / 3.0 - 2.0 / 96)
    assert pulls_foreground.sum() > 100, "the scenario must send lookups into the foreground"
    # Masked: those pixels keep the unrefracted background (blue), no red comes in.
    np.testing.assert_allclose(out[pulls_foreground][:, :3],
                               np.broadcast_to([0.1, 0.2, 0.8], (pulls_foreground.sum(), 3)),
                               atol=1e-3)
    # Control: the same object *behind* the glass (20 m) is refracted in -- it is red there.
    behind = api.run_technique("refraction_masked", _masking_inputs(fg_depth=20.0), params,
                               backend)["color"]
    assert np.all(behind[pulls_foreground][:, 0] > 0.85)
    assert np.all(behind[pulls_foreground][:, 2] < 0.1)


_BILINEAR_GLSL = """#version 450 core
layout(binding = 0) uniform sampler2D tex;
layout(binding = 1) uniform sampler2D uvs;
layout(location = 0) out vec4 o;
void main() { o = texture(tex, texelFetch(uvs, ivec2(gl_FragCoord.xy), 0).xy); }
"""
_BILINEAR_CL = """
__constant sampler_t sn = CLK_NORMALIZED_COORDS_FALSE | CLK_ADDRESS_CLAMP_TO_EDGE | CLK_FILTER_NEAREST;
__constant sampler_t sl = CLK_NORMALIZED_COORDS_TRUE | CLK_ADDRESS_CLAMP_TO_EDGE | CLK_FILTER_LINEAR;
__kernel void k(read_only image2d_t tex, read_only image2d_t uvs, __global float4 *o,
                const int2 size) {
    int2 p = (int2)(get_global_id(0), get_global_id(1));
    o[p.y * size.x + p.x] = read_imagef(tex, sl, read_imagef(uvs, sn, p).xy);
}
"""


# Hand-written sources, one per language: the runners named here run exactly these.
@pytest.mark.parametrize("backend", ["glsl", "opencl"])
def test_bilinear_filtering_is_full_precision_here(backend):
    """The refraction/reflection tolerances assume float32 filter weights (llvmpipe, PoCL):
    then a bilinear lookup differs from the float64 one only by the float32 rounding of
    u * size (<= 0.5 ULP of 48, 1.9e-6 texel here); a backend with 8-bit weights (common on
    GPUs) differs by up to a texel step / 512 (~2e-3 here) and would need other tolerances --
    this says so instead of a puzzling validation failure."""
    from shadergen.runners import RunRequest
    runner = require_runner(backend)
    rng = np.random.default_rng(1)
    tex = rng.uniform(0, 1, (32, 48, 4)).astype(np.float32)
    uvs = rng.uniform(-0.1, 1.1, (32, 48, 4)).astype(np.float32)
    src, entry = (_BILINEAR_GLSL, "main") if backend == "glsl" else (_BILINEAR_CL, "k")
    out = runner.run(RunRequest(source=src, entry=entry, size=(48, 32),
                                textures={"tex": tex, "uvs": uvs},
                                filters={"tex": "linear", "uvs": "nearest"}, outputs=["o"]))["o"]
    err = np.abs(out - texture.sample_linear(tex, uvs[..., :2].astype(np.float64))).max()
    print(f"{backend}: bilinear vs float64, max abs {err:.2e}")
    assert err < 1e-5


def test_reference_optics_obey_snell_and_mirror_laws():
    rng = np.random.default_rng(3)
    n = normalize(rng.normal(size=(500, 3)))
    i = normalize(rng.normal(size=(500, 3)))
    i = np.where((dot(n, i) > 0)[:, None], -i, i)          # incident onto the surface
    eta = 1.0 / 1.5
    t = refract(i, n, eta)
    np.testing.assert_allclose(np.linalg.norm(t, axis=-1), 1.0, atol=1e-12)
    sin_i = np.linalg.norm(np.cross(i, n), axis=-1)
    sin_t = np.linalg.norm(np.cross(t, n), axis=-1)
    np.testing.assert_allclose(sin_t, eta * sin_i, atol=1e-12)  # Snell: n1 sin = n2 sin
    assert np.all(dot(t, n) < 0)                             # goes into the surface
    r = reflect(i, n)
    np.testing.assert_allclose(dot(r, n), -dot(i, n), atol=1e-12)
    # Total internal reflection (from inside glass, eta = 1.5, grazing) gives zero.
    assert np.all(refract(np.array([[1.0, 0.0, -0.01]]) / np.hypot(1, 0.01),
                          np.array([[0.0, 0.0, 1.0]]), 1.5) == 0.0)


def test_the_scene_camera_matches_the_projection_parameter():
    """A point on a pixel's camera ray projects back to that pixel with proj = (2 h / w, 2):
    an unrefracted ray reads the back buffer where it started."""
    w, h = 40, 24
    p = camera_rays(w, h) * 3.7
    proj = (1.0 / (TAN_HALF_FOV_Y * w / h), 1.0 / TAN_HALF_FOV_Y)
    np.testing.assert_allclose(project(p, proj), texture.pixel_uv(h, w), atol=1e-12)
