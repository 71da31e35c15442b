"""edge_aa_depth (seed slides 19-20, the "more hacky" variant): it validates on every target;
the depth the screen-door pass offset makes the plain detector blur the dither of a surface
whose real depth is close to the background (where edge_aa without its hint does not), and
a bias of 0 leaves no such edges."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen import api
from shadergen.target import targets
from shadergen.techniques.edge_aa_depth.inputs import DEPTH_BIAS, biased_normal_depth
from shadergen.testing import require_runner

SIZE = (96, 64)            # not square: a swapped x/y shows up
THRESHOLD = 0.1            # depth_threshold's default


def _dither_boundaries(flags: np.ndarray) -> np.ndarray:
    """Pixels inside the screen-door leaf (2 pixels in from the box of its kept pixels, so
    not its outline) with both a kept and a killed pixel in their 3x3 neighbourhood."""
    ys, xs = np.nonzero(flags)
    inner = np.zeros(flags.shape, bool)
    inner[ys.min() + 2:ys.max() - 1, xs.min() + 2:xs.max() - 1] = True
    pad = np.pad(flags, 1, mode="edge")
    h, w = flags.shape
    near = [pad[1 + dy:1 + dy + h, 1 + dx:1 + dx + w] for dy in (-1, 0, 1) for dx in (-1, 0, 1)]
    return inner & (np.max(near, 0) > 0) & (np.min(near, 0) == 0)


def _leaf(size=SIZE):
    """edge_aa's default inputs (its flags say where the leaf kept pixels) and the boundary
    pixels of the leaf's dither."""
    plain = api.default_inputs("edge_aa", size)
    return plain, _dither_boundaries(plain["flags"][..., 0] > 0.5)


@pytest.mark.parametrize("target", sorted(targets()))
def test_edge_aa_depth_validates_on_every_target(target):
    require_runner(targets()[target].runner)
    case = api.validate_technique("edge_aa_depth", backends=[target], size=SIZE)
    assert case.ok, {b.target: (b.status, b.reason, {k: m.max_abs for k, m in b.metrics.items()})
                     for b in case.backends}


def test_the_generator_only_moves_the_kept_pixels_depth():
    plain, _ = _leaf()
    biased = api.default_inputs("edge_aa_depth", SIZE)
    assert np.array_equal(biased["color"], plain["color"])
    kept = plain["flags"][..., 0] > 0.5
    step = plain["normal_depth"][..., 3] - biased["normal_depth"][..., 3]
    assert np.allclose(step[kept], DEPTH_BIAS, atol=1e-6) and np.all(step[~kept] == 0)
    assert np.array_equal(biased["normal_depth"][..., :3], plain["normal_depth"][..., :3])
    assert DEPTH_BIAS >= 2 * THRESHOLD                     # full edges at the default


@pytest.mark.parametrize("target", sorted(targets()))
def test_the_depth_hint_blurs_the_dither_where_plain_edge_aa_does_not(target):
    require_runner(targets()[target].runner)
    plain, edge = _leaf()
    assert edge.sum() > 100                                # the three dithered bands
    z = plain["normal_depth"][..., 3]
    assert 0 < np.max(np.abs(z[edge] - 4.0)) < THRESHOLD   # the leaf is close to the wall
    depth = api.run_technique("edge_aa_depth", None, {}, backend=target, size=SIZE)
    unhinted = api.run_technique("edge_aa", plain, {"hint": False}, backend=target)
    hinted = api.run_technique("edge_aa", plain, {"hint": True}, backend=target)
    assert np.all(unhinted["edges"][..., 0][edge] == 0)   # edge_aa without hint: no edges
    assert np.all(depth["edges"][..., 0][edge] == 1.0)    # the depth steps: full edges
    # ... so the dither blends as with the flag hint, without the flags channel
    assert np.max(np.abs(depth["color"] - hinted["color"])[edge]) < 1e-6
    assert np.max(np.abs(depth["color"] - unhinted["color"])[edge]) > 0.05


@pytest.mark.parametrize("target", sorted(targets()))
def test_a_zero_bias_gives_no_dither_edges(target):
    require_runner(targets()[target].runner)
    plain, edge = _leaf()
    w, h = SIZE
    flat = biased_normal_depth(w, h, np.random.default_rng(0), bias=0.0)
    assert np.array_equal(flat, plain["normal_depth"])      # exactly edge_aa's G-buffer
    out = api.run_technique("edge_aa_depth", {"color": plain["color"], "normal_depth": flat},
                            {}, backend=target)
    assert np.all(out["edges"][..., 0][edge] == 0)
    unhinted = api.run_technique("edge_aa", plain, {"hint": False}, backend=target)
    for o in ("color", "edges"):                            # edge_aa's detector, flag aside
        assert np.max(np.abs(out[o] - unhinted[o])) < 1e-6
