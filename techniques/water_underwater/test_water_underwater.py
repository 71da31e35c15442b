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
def test_extinction_decreases_with_ray_length_per_channel(backend):
    require_runner(targets()[backend].runner)
    inputs = _white_bottom()
    out = api.run_technique("water_underwater", inputs,
                            UNDER | {"scattering": 0.0, "dispersion": 0.0}, backend)["color"]
    water = inputs["surface"][..., 3] > 0
    c, d = out[water][:, :3].astype(np.float64), out[water][:, 3].astype(np.float64)
    assert d.max() > 3.0 and d.min() < 0.5                   # a real range of depths
    order = np.argsort(d)
    for ch in range(3):                                      # monotonic in D, each channel
        assert np.all(np.diff(c[order, ch]) <= 1e-6), ch
    ext = np.asarray(UNDER["extinction"])
    # exp(-extinction D) of its own D: exp on llvmpipe 11 ULP, on values <= 1
    assert np.abs(c - np.exp(-ext * d[:, None])).max() < 1e-5
    deep = d > 1.0                                           # red goes first, then green
    assert np.all(c[deep, 0] < c[deep, 1]) and np.all(c[deep, 1] < c[deep, 2])


@pytest.mark.parametrize("backend", TARGETS)
def test_scattering_tends_to_the_scatter_colour(backend):
    require_runner(targets()[backend].runner)
    inputs = _white_bottom()
    colour = [0.1, 0.3, 0.2]
    out = api.run_technique("water_underwater", inputs,
                            UNDER | {"scattering": 40.0, "scatter_color": colour}, backend)
    c = out["color"].astype(np.float64)
    far = (inputs["surface"][..., 3] > 0) & (c[..., 3] > 0.5)   # exp(-20): fully scattered
    assert far.sum() > 100
    assert np.abs(c[far][:, :3] - colour).max() < 1e-6
