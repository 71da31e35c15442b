"""edge_aa (seed slides 19-20): the hint blends the dither into its coverage, and real
depth/normal edges are blurred without it."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen import api
from shadergen.tables.dither import screen_door_kept
from shadergen.target import targets
from shadergen.testing import require_runner

SIZE = (96, 64)            # not square: a swapped x/y shows up


def _dithered_leaf():
    """48x48: a flat wall (colour 0) with a screen-door leaf (colour 1) on the same depth and
    normal, three bands of alpha 0.2 / 0.4 / 0.6: only the flag tells the dither apart."""
    x, y = np.meshgrid(np.arange(48), np.arange(48))
    alpha = np.array([0.2, 0.4, 0.6])[np.minimum(y // 16, 2)]
    flag = screen_door_kept(x, y, alpha).astype(float)
    nd = np.zeros((48, 48, 4))
    nd[..., 2], nd[..., 3] = 1.0, 3.0
    return {"color": np.repeat(flag[..., None], 3, -1), "normal_depth": nd,
            "flags": flag[..., None]}, flag


@pytest.mark.parametrize("target", sorted(targets()))
def test_edge_aa_hint_blends_the_dither_into_its_coverage(target):
    require_runner(targets()[target].runner)
    inputs, flag = _dithered_leaf()
    hinted = api.run_technique("edge_aa", inputs, {"hint": True}, backend=target)
    plain = api.run_technique("edge_aa", inputs, {"hint": False}, backend=target)
    assert np.array_equal(plain["color"][..., 0], flag)           # no edges: untouched
    assert np.all(plain["edges"][..., 0] == 0)
    for band, cover in enumerate((0.25, 0.5, 0.75)):
        inner = hinted["color"][16 * band + 2:16 * band + 14, 2:46, 0]
        assert np.max(np.abs(inner - cover)) < 1e-6, (target, band)


def test_edge_aa_blurs_real_depth_and_normal_edges_without_the_hint():
    for b in ("glsl", "opencl"):
        require_runner(b)
    inputs = api.default_inputs("edge_aa", SIZE)
    out = api.run_technique("edge_aa", inputs, {"hint": False}, backend="glsl")
    e = out["edges"][..., 0]
    z = inputs["normal_depth"][..., 3]
    jump = np.zeros(z.shape, bool)
    jump[:, 1:] |= np.abs(np.diff(z, axis=1)) > 0.2
    assert np.all(e[jump] == 1.0) and 0 < np.mean(e) < 0.2
