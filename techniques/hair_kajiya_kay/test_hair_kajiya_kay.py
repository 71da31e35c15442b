"""Hair techniques (catalogue section 6, seed slides 73-77): the example scene on every
backend; and hair_kajiya_kay's behaviour that can fail -- Kajiya-Kay peaks where T.H = 0 with
the value the formula gives, is symmetric in the tangent's sign except for smoothstep's
attenuation, its shift moves the peak to (T + sN).H = 0; the three direction sources agree
(for hair_ward too)."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen.testing import EXAMPLES, require_runner
from shadergen import api
from shadergen.target import targets
from shadergen.techniques._testing.hair_strands import W, H, flat

BACKENDS = ["glsl", "glsl_es", "opencl", "vulkan"]       # the example scene's targets
ANG = np.linspace(-np.pi, np.pi, W)


def test_the_example_scene_validates_on_every_backend():
    for b in BACKENDS:
        require_runner(b)
    report = api.validate_file(EXAMPLES / "hair.sg")
    assert report.ok, report.failures
    assert sorted({c.technique for c in report.cases}) == [
        "hair_kajiya_kay", "hair_smart_blur", "hair_ward", "hair_ward_pass", "screen_door"]
    assert report.ran == len(BACKENDS) * 6


def _tangents(ang):
    """Unit tangents in the plane z = 0 (perpendicular to N = z) at angle `ang` from x."""
    a = np.broadcast_to(ang, (H, W))
    return np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], -1)


# V = z, L = x: H = (1, 0, 1)/sqrt 2, so T.H = cos(ang) / sqrt 2 for the tangents above.
KK = {"camera_pos": [0.0, 0.0, 10.0], "light_pos": [10.0, 0.0, 0.0], "shift1": 0.0,
      "shift2": 0.0, "exponent1": 64.0, "color1": [1.0, 1.0, 1.0], "color2": [0.0, 0.0, 0.0],
      "intensity": 1.0, "light_color": [1.0, 1.0, 1.0], "sparkle": 0.0}


def _kk(backend, inputs, **params):
    return api.run_technique("hair_kajiya_kay", inputs, KK | params, backend)["specular"][0, :, 0]


def _t_dot_h(inputs):
    """T.H with T the tangent as the technique reads it (stored float16, then unit)."""
    t = api.prepare_inputs("hair_kajiya_kay", inputs)[0]["tangent"][0, :, :3].astype(float)
    t[:, 2] = 0.0                                  # perpendicular to N = z (Gram-Schmidt)
    t /= np.linalg.norm(t, axis=-1, keepdims=True)
    return t @ (np.array([1.0, 0.0, 1.0]) / np.sqrt(2.0))


def _smoothstep(e0, e1, x):
    t = np.clip((x - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3 - 2 * t)


@pytest.mark.parametrize("backend", sorted(targets()))
def test_kajiya_kay_peaks_where_t_dot_h_is_zero_and_follows_the_formula(backend):
    require_runner(targets()[backend].runner)
    inputs = flat(_tangents(ANG))
    out = _kk(backend, inputs)
    c = _t_dot_h(inputs)
    # The formula itself: smoothstep(-1, 0, T.H) sin(T, H)^64 (dc amplified by <= 0.61 x 8).
    np.testing.assert_allclose(out, _smoothstep(-1, 0, c) * (1 - c * c) ** 32, atol=1e-5)
    # Maximal (= colour x intensity x light = 1) exactly where T is perpendicular to H.
    peaks = np.flatnonzero(out > out.max() - 1e-6)
    assert set(np.round(np.degrees(ANG[peaks]))) <= {-90.0, 90.0}, ANG[peaks]
    assert abs(out.max() - 1.0) < 1e-5


@pytest.mark.parametrize("backend", sorted(targets()))
def test_kajiya_kay_tangent_sign_only_changes_the_smoothstep_factor(backend):
    require_runner(targets()[backend].runner)
    ang = np.linspace(-1.4, 1.4, W)        # T.H = cos(ang)/sqrt 2 > 0
    plus = _kk(backend, flat(_tangents(ang)))
    minus = _kk(backend, flat(-_tangents(ang)))
    c = _t_dot_h(flat(_tangents(ang)))          # float16 rounds -T and T alike
    # sin(T, H) is the same for -T; smoothstep(-1, 0, -c) < 1 attenuates the flipped side.
    np.testing.assert_allclose(minus, _smoothstep(-1, 0, -c) * plus, atol=2e-6)
    side = (c > 0.3) & (plus > 1e-4)                # smoothstep(-1, 0, -0.3) = 0.78
    assert side.sum() > 20 and np.all(minus[side] < 0.8 * plus[side])


@pytest.mark.parametrize("backend", sorted(targets()))
def test_kajiya_kay_shift_moves_the_peak_to_the_shifted_tangent(backend):
    require_runner(targets()[backend].runner)
    ang = np.linspace(0.0, np.pi, W)
    # shift s: (T + s N).H = 0 <=> cos(ang) = -s; the per-strand shift (tangent.w) adds.
    by_param = _kk(backend, flat(_tangents(ang)), shift1=0.25)
    by_texture = _kk(backend, flat(_tangents(ang), shift=0.25))
    np.testing.assert_allclose(by_texture, by_param, atol=1e-6)
    peak = ang[np.argmax(by_param)]
    assert abs(np.cos(peak) + 0.25) < 0.02, np.cos(peak)
    unshifted = ang[np.argmax(_kk(backend, flat(_tangents(ang))))]
    assert abs(np.cos(unshifted)) < 0.02


@pytest.mark.parametrize("technique", ["hair_kajiya_kay", "hair_ward"])
@pytest.mark.parametrize("backend", sorted(targets()))
def test_direction_map_and_uv_rotation_turn_the_tangent_alike(backend, technique):
    require_runner(targets()[backend].runner)
    base = flat(_tangents(np.linspace(-1.0, 1.0, W)))
    if technique == "hair_ward":
        del base["spec_mask"]
    params = {"camera_pos": [0.3, -0.2, 10.0], "light_pos": [10.0, 2.0, 3.0]}
    out = "specular"
    # An 8-bit direction map: the angle it encodes is what the UV rotation is given.
    rg = np.array([200, 220]) / 255.0
    angle = np.degrees(np.arctan2(2 * rg[1] - 1, 2 * rg[0] - 1))
    mapped = dict(base, direction_map=np.broadcast_to([*rg, 0.0], (H, W, 3)))
    a = api.run_technique(technique, mapped, params | {"direction": 1}, backend)[out]
    b = api.run_technique(technique, base, params | {"direction": 2, "uv_rotation": angle},
                          backend)[out]
    # float32 rounding of the rotation, amplified by the lobes (<= 0.61 sqrt(e) for
    # Kajiya-Kay, tolerance reasons in the technique.toml files)
    np.testing.assert_allclose(a, b, atol=1e-5)
    # Rotating by 90 deg is the geometry tangent N x T; and the rotation does change things.
    turned = dict(base, tangent=np.concatenate(
        [np.cross([0.0, 0.0, 1.0], base["tangent"][..., :3]), base["tangent"][..., 3:]], -1))
    c = api.run_technique(technique, base, params | {"direction": 2, "uv_rotation": 90.0},
                          backend)[out]
    d = api.run_technique(technique, turned, params | {"direction": 0}, backend)[out]
    np.testing.assert_allclose(c, d, atol=1e-5)
    assert np.max(np.abs(c - b)) > 1e-2
