"""water_underwater (catalogue section 7, seed slides 86-91): behaviour that can fail -- the
light from below the surface decays with the ray length per channel, red first, and tends to
the scattered colour. Validation on every target is tests/test_catalogue.py's."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen import api
from shadergen.catalog import techniques
from shadergen.target import targets
from shadergen.testing import require_runner

TARGETS = sorted(targets())   # every backend, each skipped where its runner cannot start

UNDER = {n: p.default for n, p in techniques()["water_underwater"].params.items()}


def _white_bottom(size=(96, 64)):
    """The validation scene with a white back buffer (its depths kept) and flat water."""
    inputs = api.default_inputs("water_underwater", size)
    for name in ("backbuffer", "backbuffer_blur"):
        inputs[name] = inputs[name].copy()
        inputs[name][..., :3] = 1.0
    inputs["normal"] = np.broadcast_to([0.0, 1.0, 0.0, 0.0], inputs["normal"].shape).copy()
    return inputs


@pytest.mark.parametrize("backend", TARGETS)
def test_extinction_runs_down_to_the_sampled_point_and_up_the_ray(backend):
    """Slide 90's extinct(L, distanceToSurface) with slide 88's ray length: with scattering
    off, each channel is exp(-extinction_c (d_s + D)), one path d_s + D for all three
    channels, d_s the sampled point's depth under the surface: 0 <= d_s <= D, and > 0 where
    the bottom is deep (one depth D for every term, the old form, fails)."""
    require_runner(targets()[backend].runner)
    inputs = _white_bottom()
    out = api.run_technique("water_underwater", inputs,
                            UNDER | {"scattering": 0.0, "dispersion": 0.0}, backend)["color"]
    water = inputs["surface"][..., 3] > 0
    c, d = out[water][:, :3].astype(np.float64), out[water][:, 3].astype(np.float64)
    assert d.max() > 3.0 and d.min() < 0.5                   # a real range of depths
    ext = np.asarray(UNDER["extinction"])
    path = -np.log(np.maximum(c, 1e-30)) / ext               # per channel: d_s + D
    lit = c.min(-1) > 1e-3           # float32 exp and log: the path is good to ~1e-4 m there
    assert lit.sum() > 100
    spread = path[lit].max(-1) - path[lit].min(-1)
    assert spread.max() < 1e-3 * (1.0 + path[lit].max())     # the same path in every channel
    d_s = path[lit, 2] - d[lit]
    assert d_s.min() > -1e-3 and np.all(d_s <= d[lit] + 1e-3)
    assert d_s.max() > 0.5                                   # the ray's own D is not the path
    order = np.argsort(path[:, 2])
    for ch in range(3):                                      # monotonic in the path
        assert np.all(np.diff(c[order, ch]) <= 1e-6), ch
    deep = path[:, 2] > 1.0                                  # red goes first, then green
    assert np.all(c[deep, 0] < c[deep, 1]) and np.all(c[deep, 1] < c[deep, 2])


@pytest.mark.parametrize("backend", TARGETS)
def test_scattering_tends_to_the_sky_light_scattered_into_the_ray(backend):
    """scatter(sL, distanceToCamera, attackAngle) (slide 90): fully scattered, the light is
    scatter_color extinct by the depth of the ray's middle, D cos(theta_t) / 2, theta_t the
    refracted attack angle: one depth z for every channel, 0 < z <= D / 2, larger where the
    eye looks down more steeply (cos theta_t -> 1) at the same D."""
    require_runner(targets()[backend].runner)
    inputs = _white_bottom()
    colour = [0.1, 0.3, 0.2]
    out = api.run_technique("water_underwater", inputs,
                            UNDER | {"scattering": 40.0, "scatter_color": colour}, backend)
    c = out["color"].astype(np.float64)
    far = (inputs["surface"][..., 3] > 0) & (c[..., 3] > 0.5)   # exp(-20): fully scattered
    assert far.sum() > 100
    ext = np.asarray(UNDER["extinction"])
    z = -np.log(c[far][:, :3] / colour) / ext                # per channel: the depth
    assert np.abs(z - z[:, :1]).max() < 1e-4
    dist = c[far][:, 3]
    ratio = z[:, 0] / (0.5 * dist)                           # cos(theta_t)
    # flat water, air to water: cos(theta_t) >= sqrt(1 - 1 / ior^2) (grazing) and <= 1
    lo = np.sqrt(1.0 - 1.0 / UNDER["ior"] ** 2)
    assert ratio.min() > lo - 1e-4 and ratio.max() < 1.0 + 1e-4
    assert ratio.max() - ratio.min() > 0.01                  # the attack angle matters
