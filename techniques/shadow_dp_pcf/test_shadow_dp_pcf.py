"""shadow_dp_pcf (seed slides 10-11): the square-ring patterns are slide 11's gPCFJitter, the
validation inputs keep depth tests off their discontinuity, and shadows soften with the
jitter on both paraboloids."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen import api
from shadergen.tables import jitter as jt
from shadergen.target import targets
from shadergen.techniques.shadow_dp_pcf.reference import compare_margin
from shadergen.testing import require_runner

SIZE = (96, 64)            # not square: a swapped x/y shows up


def test_two_square_ring_patterns_are_slide_11s_gpcfjitter():
    """gPCFJitter1/2 of slide 11: Index 0 = plus, Index 1 = cross."""
    j1 = [(0.5, 0.0, -0.5, 0.0), (0.5, 0.5, -0.5, -0.5)]
    j2 = [(0.0, 0.5, 0.0, -0.5), (0.5, -0.5, -0.5, 0.5)]
    t = jt.alternating_table(2, 4, "square_ring")
    for index in (0, 1):
        slide = {j1[index][:2], j1[index][2:], j2[index][:2], j2[index][2:]}
        assert set(map(tuple, t[index] + 0.0)) == slide


@pytest.mark.parametrize("size", [SIZE, (128, 128)])
def test_shadow_inputs_keep_depth_tests_off_their_discontinuity(size):
    """What the tolerance relies on: every depth test is far from a float32 tie."""
    inputs = api.default_inputs("shadow_dp_pcf", size)
    for params in ({"patterns": 2, "jitter_distance": 0.003}, {"patterns": 4, "jitter_distance": 0.008}):
        values = {"bias": 0.03, "far": 4.0, "light_pos": [0.0, 0.0, 0.0]} | params
        assert compare_margin(inputs, values) > 1e-5


@pytest.mark.parametrize("target", sorted(targets()))
def test_shadows_soften_with_the_jitter_and_use_both_paraboloids(target):
    require_runner(targets()[target].runner)
    inputs = api.default_inputs("shadow_dp_pcf", (128, 64))
    partial = []
    for params in ({"jitter_distance": 0.0}, {"jitter_distance": 0.003},
                   {"jitter_distance": 0.008, "patterns": 4}):
        v = api.run_technique("shadow_dp_pcf", inputs, params, backend=target)["shadow"][..., 0]
        assert v.min() == 0.0 and v.max() == 1.0
        for half in (v[:, :64], v[:, 64:]):             # floor (front) and ceiling (back)
            assert np.mean(half < 0.5) > 0.02
        partial.append(np.mean((v > 0) & (v < 1)))
    assert partial[0] < partial[1] < partial[2]
