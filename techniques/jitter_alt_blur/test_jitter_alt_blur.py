"""jitter_alt_blur (seed slides 6, 8-9): other pattern counts validate, the alternating
patterns cover the footprint once, and neighbouring pixels hold every pattern."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen import api
from shadergen.reference.pixels import pattern_index
from shadergen.tables import jitter as jt
from shadergen.target import targets
from shadergen.testing import require_runner


@pytest.mark.parametrize("target", sorted(targets()))
@pytest.mark.parametrize("params", [{"patterns": 3, "taps": 5, "poisson": False},
                                    {"patterns": 8, "taps": 2}, {"patterns": 1, "taps": 6}])
def test_alternating_pattern_counts_validate(params, target):
    """Other K x M than the example's: the pattern picked per pixel matches the reference."""
    require_runner(targets()[target].runner)
    case = api.validate_technique("jitter_alt_blur", params, backends=[target], size=(40, 24))
    assert case.ok, {b.target: {k: m.max_abs for k, m in b.metrics.items()}
                     for b in case.backends}


@pytest.mark.parametrize("k,m,kind", [(2, 4, "square_ring"), (4, 4, "square_ring"),
                                      (3, 5, "poisson"), (8, 2, "uniform"), (1, 6, "poisson")])
def test_the_patterns_together_cover_the_footprint_once(k, m, kind):
    table = jt.alternating_table(k, m, kind)
    foot = jt.square_ring(k) if kind == "square_ring" else jt.disk_table(k * m, kind)
    got = sorted(map(tuple, np.round(table.reshape(-1, 2), 6)))
    assert got == sorted(map(tuple, np.round(foot, 6)))        # every point, each once
    if k > 1 and m >= 4:   # each pattern spans all directions: its taps' mean is near 0
        assert np.all(np.hypot(*table.mean(1).T) < 0.5 * np.hypot(*table.reshape(-1, 2).T).mean())


@pytest.mark.parametrize("k", [2, 3, 4, 8])
def test_neighbouring_pixels_hold_every_pattern(k):
    x, y = np.meshgrid(np.arange(16), np.arange(16))
    pat = pattern_index(x, y, k)                                 # the reference's rule
    assert np.array_equal(pat, (x + y * jt.pattern_stride(k)) % k)   # the template's table
    if k == 2:
        assert np.array_equal(pat, (x + y) % 2)                 # slide 11's checkerboard
    for row in pat:
        assert all(len(set(row[i:i + k])) == k for i in range(16 - k))
    if k == 4:
        blocks = pat.reshape(8, 2, 8, 2).transpose(0, 2, 1, 3).reshape(64, 4)
        assert all(sorted(b) == [0, 1, 2, 3] for b in blocks)
