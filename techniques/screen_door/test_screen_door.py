"""screen_door (seed slides 14-18): exactly the five coverage levels, and the kill before any
other fetch."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen import api
from shadergen.render import render_variant
from shadergen.target import targets
from shadergen.testing import require_runner


def _alpha_blocks(fade: float = 1.0):
    """32x32 alpha map, one 2x2 block per 8-bit alpha k / 255 (k = 0..255)."""
    k = np.arange(256).reshape(16, 16)
    alpha = np.kron(k, np.ones((2, 2))) / 255.0
    return {"alpha_map": alpha[..., None], "albedo": np.full((32, 32, 3), 0.5)}, k / 255.0


@pytest.mark.parametrize("target", sorted(targets()))
@pytest.mark.parametrize("fade", [1.0, 0.5])
def test_screen_door_gives_exactly_the_five_coverage_levels(fade, target):
    require_runner(targets()[target].runner)
    inputs, alpha = _alpha_blocks()
    a = np.float32(alpha) * np.float32(fade)
    want = np.select([a <= 0, a < np.float32(0.26), a < np.float32(0.51), a < np.float32(0.76)],
                     [0.0, 0.25, 0.5, 0.75], 1.0)
    g = api.run_technique("screen_door", inputs, {"fade": fade}, backend=target)["gbuffer"]
    cover = g[..., 3].reshape(16, 2, 16, 2).mean(axis=(1, 3))
    assert np.array_equal(cover, want), target
    assert set(np.unique(cover)) == ({0.0, 0.25, 0.5, 0.75, 1.0} if fade == 1.0 else
                                     {0.0, 0.25, 0.5})
    kept = g[..., 3] > 0
    assert np.all(g[kept, :3] == np.float32(np.round(0.5 * 255) / 255))
    assert np.all(g[~kept] == 0)
    # at 25 % the one pixel kept is (even, even): threshold 0.0 at index 0
    quarter = np.argwhere(cover == 0.25)[0] * 2
    assert kept[quarter[0], quarter[1]] and kept[quarter[0]:quarter[0] + 2,
                                                  quarter[1]:quarter[1] + 2].sum() == 1


@pytest.mark.parametrize("backend", sorted(targets()))
def test_screen_door_kills_before_any_other_fetch(backend):
    src = render_variant(api._variant("screen_door", backend, None))
    kill = src.index("SG_KILL;")                  # the body's kill (the prelude #defines it)
    assert src.index("alpha_map, sg_pixel") < kill < src.index("albedo, sg_pixel")
