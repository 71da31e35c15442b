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
