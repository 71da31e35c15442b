"""jitter_alt_texel (seed slides 8-9, 11): the texel patterns are slide 11's plus and cross,
cover the nearest texels once, sample only texel centres (no filtering), and other pattern
counts validate on every target."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen import api
from shadergen.tables import jitter as jt
from shadergen.target import targets
from shadergen.testing import require_runner


def test_two_patterns_of_four_are_slide_11s_plus_and_cross():
    t = jt.alternating_table(2, 4, "texel")
    assert sorted(map(tuple, t[0])) == [(-1, 0), (0, -1), (0, 1), (1, 0)]
    assert sorted(map(tuple, t[1])) == [(-1, -1), (-1, 1), (1, -1), (1, 1)]


@pytest.mark.parametrize("k,m", [(2, 4), (4, 4), (3, 5), (8, 2), (1, 12)])
def test_the_patterns_cover_the_nearest_texels_once(k, m):
    t = jt.alternating_table(k, m, "texel").reshape(-1, 2)
    assert np.array_equal(t, np.round(t)) and not np.any(np.all(t == 0, -1))
    got = sorted(map(tuple, t))
    assert got == sorted(map(tuple, jt.texel_footprint(k * m))) and len(set(got)) == k * m
    r2 = np.sum(jt.texel_footprint(k * m) ** 2, -1)
    assert np.all(np.diff(r2) >= 0)                        # nearest first


@pytest.mark.parametrize("target", sorted(targets()))
@pytest.mark.parametrize("params", [{"patterns": 3, "taps": 5, "spacing": 3},
                                    {"patterns": 8, "taps": 2}, {"patterns": 1, "taps": 16}])
def test_texel_pattern_counts_validate(params, target):
    require_runner(targets()[target].runner)
    case = api.validate_technique("jitter_alt_texel", params, backends=[target], size=(40, 24))
    assert case.ok, {b.target: {k: m.max_abs for k, m in b.metrics.items()} for b in case.backends}


@pytest.mark.parametrize("target", sorted(targets()))
def test_only_texel_centres_are_read(target):
    """A checkerboard of 0 and 1 texels: any filtered read between texels would give a value
    strictly between; every output is a mean of whole texels (a multiple of 1/M), and with
    spacing 2 on the plus pattern every sample lands on the pixel's own colour."""
    require_runner(targets()[target].runner)
    h, w = 16, 20
    y, x = np.mgrid[0:h, 0:w]
    board = ((x + y) % 2).astype(float)
    light = np.repeat(board[..., None], 4, -1)
    out = api.run_technique("jitter_alt_texel", {"light": light}, {"spacing": 1},
                            backend=target)["blurred"][..., 0]
    assert np.allclose(out * 4, np.round(out * 4), atol=1e-6)
    inner = (slice(2, -2), slice(2, -2))
    # plus pattern (k = 0, even x + y): the 4 edge neighbours are the other colour
    assert np.allclose(out[inner][((x + y) % 2 == 0)[inner]], 1.0)
    two = api.run_technique("jitter_alt_texel", {"light": light}, {"spacing": 2},
                            backend=target)["blurred"][..., 0]
    assert np.allclose(two[inner], board[inner])           # 2 texels away: the same colour
