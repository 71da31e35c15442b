"""translucency_lerp (catalogue section 3, seed slides 47-48): translucency 0 shows the back
buffer, more translucency blurs it."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen.testing import require_runner
from shadergen import api
from shadergen.target import targets

SIZE = (96, 64)            # not square: a swapped x/y shows up


@pytest.mark.parametrize("backend", sorted(targets()))
def test_translucency_zero_shows_the_back_buffer_and_more_blurs_it(backend):
    require_runner(targets()[backend].runner)
    inputs = api.default_inputs("translucency_lerp", SIZE)
    tint = [1.0, 1.0, 1.0]
    # no refraction offset (the scene's own projection, glass_scene.py), no lighting
    plain = {"ior": 1.0, "scatter": [0.0, 0.0, 0.0], "proj": [2.0 * SIZE[1] / SIZE[0], 2.0]}
    clear = api.run_technique("translucency_lerp", inputs,
                              plain | {"translucency": 0.0, "tint": tint}, backend)["color"]
    # the projected uv is the pixel's up to float32 rounding (a few 1e-7 of a texel times a
    # neighbour step of <= ~4)
    np.testing.assert_allclose(clear[..., :3], inputs["backbuffer"][..., :3], atol=1e-5)
    frosted = api.run_technique("translucency_lerp", inputs, plain | {"translucency": 1.0,
                                                                      "tint": tint}, backend)["color"]
    cov = inputs["translucency_map"][..., 3] > 0
    high = cov & (inputs["translucency_map"][..., 0] > 0.6)
    # Local contrast (neighbour differences) inside the strongly translucent region drops.
    def contrast(img):
        return np.abs(np.diff(img[..., :3], axis=1))[high[:, 1:] & high[:, :-1]].mean()
    assert contrast(frosted) < 0.5 * contrast(clear)


@pytest.mark.parametrize("backend", sorted(targets()))
def test_the_refraction_offset_and_the_lighting_term(backend):
    """Slides 47-48: the pyramid is read at the refracted uv (ior 1.2 moves the background
    under the surface, ior 1 does not), and the SSS lighting term adds scatter * light *
    wrapped N.L over the surface (and nothing off it)."""
    require_runner(targets()[backend].runner)
    inputs = api.default_inputs("translucency_lerp", SIZE)
    cov = inputs["translucency_map"][..., 3]
    base = {"translucency": 0.0, "tint": [1.0, 1.0, 1.0], "scatter": [0.0, 0.0, 0.0],
            "proj": [2.0 * SIZE[1] / SIZE[0], 2.0]}
    flat = api.run_technique("translucency_lerp", inputs, base | {"ior": 1.0}, backend)["color"]
    bent = api.run_technique("translucency_lerp", inputs, base | {"ior": 1.2}, backend)["color"]
    assert np.max(np.abs(bent - flat)[cov == 1.0]) > 0.05
    assert np.array_equal(bent[cov == 0.0], flat[cov == 0.0])
    scatter = [0.2, 0.1, 0.05]
    lit = api.run_technique("translucency_lerp", inputs, base | {"ior": 1.0, "scatter": scatter,
                                                                 "wrap": 0.0}, backend)["color"]
    n = inputs["normal"][..., :3].astype(np.float64)
    n /= np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-12)
    l = np.array([0.4, 0.6, 0.7]) / np.linalg.norm([0.4, 0.6, 0.7])
    want = cov[..., None] * np.array(scatter) * np.array([1.0, 0.95, 0.9]) * \
        np.clip(n @ l, 0.0, 1.0)[..., None]
    assert np.allclose((lit - flat)[..., :3][cov > 0], want[cov > 0], atol=1e-5)
