"""Glass and translucency techniques (catalogue section 3, seed slides 27-31 and 47-48):
validation on both backends, and behaviour that can fail -- refraction masking rejects
foreground pixels, the Fresnel mix goes from refraction at normal incidence to reflection at
grazing incidence, a pyramid level halves the size and keeps the mean brightness."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen.testing import EXAMPLES, require_runner
from shadergen import api
from shadergen.catalog import techniques
from shadergen.inputs import make_inputs, quantize
from shadergen.reference import glass as ref
from shadergen.reference import texture

TECHNIQUES = ["refraction_masked", "reflection_spheremap", "reflection_dual_paraboloid",
              "glass_fresnel", "pyramid_downsample", "translucency_lerp"]
BACKENDS = ["glsl", "opencl"]
SIZE = (96, 64)            # not square: a swapped x/y shows up


def test_the_example_scene_validates_on_both_backends():
    for b in BACKENDS:
        require_runner(b)
    report = api.validate_file(EXAMPLES / "glass.sg")
    assert report.ok, report.failures
    assert sorted({c.technique for c in report.cases}) == sorted(TECHNIQUES)
    assert report.ran == 2 * len(TECHNIQUES)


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


@pytest.mark.parametrize("backend", BACKENDS)
def test_refraction_masking_rejects_foreground_pixels(backend):
    require_runner(backend)
    params = {"ior": 1.5, "ray_length": 3.0, "mask_softness": 0.25, "tint": [1.0, 1.0, 1.0]}
    inputs = _masking_inputs(fg_depth=1.0)
    out = api.run_technique("refraction_masked", inputs, params, backend)["color"]
    # Which glass pixels' refracted lookups land well inside the red foreground (float64).
    s = ref.Surface(api.prepare_inputs("refraction_masked", inputs)[0])
    uv = ref.project(s.p + 3.0 * ref.refract(s.i, s.n, 1 / 1.5), (2.0, 2.0))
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


def _fresnel_inputs():
    """A plane at 4 m; left half normals face the eye (N = -I), right half are perpendicular
    to the eye ray (grazing). A back buffer with structure, so reflection != refraction."""
    w, h = 64, 32
    p = _plane(w, h, 4.0)
    i = ref.normalize(p[..., :3])
    grazing = texture.pixel_uv(h, w)[..., 0] >= 0.5
    side = ref.normalize(np.cross(i, [0.0, 1.0, 0.0]))
    nrm = np.where(grazing[..., None], side, -i)
    normal = np.concatenate([nrm, np.ones((h, w, 1))], -1)
    uv = texture.pixel_uv(h, w)
    bb = np.zeros((h, w, 4))
    bb[..., 0] = uv[..., 0]
    bb[..., 1] = 1.0 - uv[..., 1]
    bb[..., 2] = 0.5 + 0.4 * np.sin(9.0 * uv[..., 0] + 5.0 * uv[..., 1])
    bb[..., 3] = 10.0
    lv = {f"level{k}": np.full((h >> k, w >> k, 4), 0.5) for k in (1, 2, 3)}
    return {"normal": normal, "position": p, "backbuffer": bb, **lv}, grazing


@pytest.mark.parametrize("backend", BACKENDS)
def test_fresnel_mix_normal_vs_grazing_incidence(backend):
    require_runner(backend)
    inputs, grazing = _fresnel_inputs()
    common = {"tint": [1.0, 1.0, 1.0]}
    glass = api.run_technique("glass_fresnel", inputs, common | {"roughness": 0.0, "ior": 1.5},
                              backend)["color"][..., :3]
    refr = api.run_technique("refraction_masked", {k: inputs[k] for k in
                                                   ("normal", "position", "backbuffer")},
                             common | {"ior": 1.5}, backend)["color"][..., :3]
    refl = api.run_technique("reflection_spheremap", inputs, common | {"roughness": 0.0},
                             backend)["color"][..., :3]
    normal = ~grazing
    # The two components really differ, so a swapped or missing mix would show.
    assert np.mean(np.abs(refr - refl)[normal]) > 0.1
    assert np.mean(np.abs(refr - refl)[grazing]) > 0.1
    # Normal incidence: F = F0 = ((1.5 - 1) / (1.5 + 1))^2 = 0.04 -- mostly refraction.
    np.testing.assert_allclose(glass[normal], (0.96 * refr + 0.04 * refl)[normal], atol=1e-4)
    # Grazing: F -> 1 (cos is ~1e-3 off 0 after the float16 normal: F >= 0.99) -- reflection.
    assert np.max(np.abs(glass - refl)[grazing]) < 0.01
    assert np.mean(np.abs(glass - refr)[grazing]) > 0.1


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("tent", [True, False])
def test_pyramid_level_halves_size_and_keeps_mean_brightness(backend, tent):
    require_runner(backend)
    rng = np.random.default_rng(7)
    src = quantize(rng.uniform(0.0, 1.0, (48, 80, 4)), "float16")
    out = api.run_technique("pyramid_downsample", {"source": src}, {"tent": tent},
                            backend)["level"]
    assert out.shape == (24, 40, 4)
    np.testing.assert_allclose(out[..., :3].mean(axis=(0, 1)), src[..., :3].mean(axis=(0, 1)),
                               atol=1e-6)
    # A blur, not a decimation: iid noise loses variance (2x2 box: 1/4; tent: 25/256).
    ratio = out[..., :3].var() / src[..., :3].var()
    assert ratio < (0.3 if not tent else 0.15)


def test_the_pyramid_inputs_are_what_the_pyramid_stage_produces():
    """The levels every glossy/translucent technique reads (pyramid_level1) are the
    pyramid_downsample pass applied to the back buffer -- built once, shared."""
    backend = "glsl"
    require_runner(backend)
    users = [t for t in techniques().values() if "level1" in t.inputs]
    assert {t.name for t in users} >= {"glass_fresnel", "reflection_spheremap",
                                       "translucency_lerp"}
    assert all(t.inputs["level1"].kind == "pyramid_level1" for t in users)
    w, h = 48, 32
    gpu = api.run_technique("pyramid_downsample", None, {"tent": True}, backend, size=(w, h))
    level1 = make_inputs({"l": users[0].inputs["level1"]}, (2 * w, 2 * h))["l"]
    # level1 is declared at scale 0.5 of a 2w x 2h output, i.e. w x h; both stored float16.
    np.testing.assert_allclose(quantize(gpu["level"], "float16"), level1, atol=1e-3)


@pytest.mark.parametrize("backend", BACKENDS)
def test_translucency_zero_shows_the_back_buffer_and_more_blurs_it(backend):
    require_runner(backend)
    inputs = api.default_inputs("translucency_lerp", SIZE)
    tint = [1.0, 1.0, 1.0]
    clear = api.run_technique("translucency_lerp", inputs, {"translucency": 0.0, "tint": tint},
                              backend)["color"]
    np.testing.assert_allclose(clear[..., :3], inputs["backbuffer"][..., :3], atol=1e-6)
    frosted = api.run_technique("translucency_lerp", inputs, {"translucency": 1.0,
                                                              "tint": tint}, backend)["color"]
    cov = inputs["translucency_map"][..., 3] > 0
    high = cov & (inputs["translucency_map"][..., 0] > 0.6)
    # Local contrast (neighbour differences) inside the strongly translucent region drops.
    def contrast(img):
        return np.abs(np.diff(img[..., :3], axis=1))[high[:, 1:] & high[:, :-1]].mean()
    assert contrast(frosted) < 0.5 * contrast(clear)


_BILINEAR_GLSL = """#version 450 core
uniform sampler2D tex;
uniform sampler2D uvs;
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


@pytest.mark.parametrize("backend", BACKENDS)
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
    n = ref.normalize(rng.normal(size=(500, 3)))
    i = ref.normalize(rng.normal(size=(500, 3)))
    i = np.where((ref.dot(n, i) > 0)[:, None], -i, i)          # incident onto the surface
    eta = 1.0 / 1.5
    t = ref.refract(i, n, eta)
    np.testing.assert_allclose(np.linalg.norm(t, axis=-1), 1.0, atol=1e-12)
    sin_i = np.linalg.norm(np.cross(i, n), axis=-1)
    sin_t = np.linalg.norm(np.cross(t, n), axis=-1)
    np.testing.assert_allclose(sin_t, eta * sin_i, atol=1e-12)  # Snell: n1 sin = n2 sin
    assert np.all(ref.dot(t, n) < 0)                             # goes into the surface
    r = ref.reflect(i, n)
    np.testing.assert_allclose(ref.dot(r, n), -ref.dot(i, n), atol=1e-12)
    # Total internal reflection (from inside glass, eta = 1.5, grazing) gives zero.
    assert np.all(ref.refract(np.array([[1.0, 0.0, -0.01]]) / np.hypot(1, 0.01),
                              np.array([[0.0, 0.0, 1.0]]), 1.5) == 0.0)


def test_dual_paraboloid_maps_and_lookup_agree():
    """The generator stores at each texel the direction the lookup maps back to that texel."""
    from shadergen.inputs.glass import paraboloid_direction
    w = h = 16
    for front in (True, False):
        d = paraboloid_direction(w, h, front)
        np.testing.assert_allclose(np.linalg.norm(d, axis=-1), 1.0, atol=1e-12)
        inside = np.hypot(*np.meshgrid((np.arange(w) + 0.5) / w * 2 - 1,
                                       (np.arange(h) + 0.5) / h * 2 - 1)) < 1.0
        assert np.all(d[inside][:, 2] * (1.0 if front else -1.0) > 0.0)
        uv = d[..., :2] / (1.0 + np.abs(d[..., 2:3])) * 0.5 + 0.5
        np.testing.assert_allclose(uv[inside], texture.pixel_uv(h, w)[inside], atol=1e-12)


def test_the_scene_camera_matches_the_projection_parameter():
    """A point on a pixel's camera ray projects back to that pixel with proj = (2 h / w, 2):
    an unrefracted ray reads the back buffer where it started."""
    from shadergen.inputs.glass import TAN_HALF_FOV_Y, camera_rays
    w, h = 40, 24
    p = camera_rays(w, h) * 3.7
    proj = (1.0 / (TAN_HALF_FOV_Y * w / h), 1.0 / TAN_HALF_FOV_Y)
    np.testing.assert_allclose(ref.project(p, proj), texture.pixel_uv(h, w), atol=1e-12)
