"""hair_smart_blur (catalogue section 6, seed slide 74): the smart blur turns a 2x2 hair
dither into its mean, keeps what is in front of the hair out of it and leaves the frame away
from hair untouched."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen.testing import require_runner
from shadergen import api
from shadergen.target import targets


@pytest.mark.parametrize("backend", sorted(targets()))
def test_smart_blur_blends_the_dither_and_keeps_what_is_in_front_sharp(backend):
    require_runner(targets()[backend].runner)
    w, h = 48, 24
    x, y = np.meshgrid(np.arange(w), np.arange(h))
    hair_a, behind_b, front_c, wall_d = [0.8, 0.5, 0.2], [0.2, 0.3, 0.6], [0.1, 0.9, 0.1], \
        [0.5, 0.5, 0.5]
    region = x < 30                                     # hair over skin 2 cm behind it
    hair = region & ((x + y) % 2 == 0)                  # the 50 % screen-door pattern
    front = region & (x >= 20) & (y >= 12)              # an object 1 m in front (t = 5 cm)
    hair &= ~front
    colour = np.where(hair[..., None], hair_a, behind_b)
    colour = np.where(front[..., None], front_c, colour)
    wall = np.where(((x // 2 + y) % 2 == 0)[..., None], wall_d, behind_b)  # detail a blur would lose
    colour = np.where(region[..., None], colour, wall)
    wall_edge = ~region & (x >= 34)                     # a depth step away from any hair
    depth = np.where(hair, 5.0, 5.02)
    depth = np.where(front, 4.0, depth)
    depth = np.where(~region, np.where(x >= 40, 9.0, 7.0), depth)
    inputs = {"color": colour, "depth": np.stack([depth, hair.astype(float),
                                                  np.zeros_like(depth)], -1)}
    def run(front_colour):
        c = np.where(front[..., None], front_colour, colour)
        return api.run_technique("hair_smart_blur", dict(inputs, color=c),
                                 {"depth_threshold": 0.05}, backend)["color"][..., :3]
    out = run(front_c)
    src = api.prepare_inputs("hair_smart_blur", inputs)[0]["color"][..., :3]
    # Inside the dithered hair (3x3 all hair/skin), every pixel is the 50:50 mean.
    inner = np.zeros_like(region)
    inner[1:-1, 1:19] = True
    mean = 0.5 * (src[hair & inner][0] + src[~hair & inner & ~front][0])
    np.testing.assert_allclose(out[inner], np.broadcast_to(mean, out[inner].shape), atol=1e-6)
    # The object in front keeps its colour, and the hair and skin next to it take nothing
    # from it: recolouring it changes no pixel outside it.
    np.testing.assert_allclose(out[front], src[front], atol=1e-6)
    other = run([0.9, 0.0, 0.9])
    touching = region & ~front & (x >= 19) & (y >= 11)
    assert touching.sum() > 10
    np.testing.assert_array_equal(other[~front], out[~front])
    # Control: where the object is only 2 cm in front (< t), it does blend in.
    depth2 = np.where(front, 4.98, depth)
    inputs = dict(inputs, depth=np.stack([depth2, hair.astype(float), np.zeros_like(depth)], -1))
    assert np.max(np.abs(run([0.9, 0.0, 0.9])[touching] - run(front_c)[touching])) > 0.05
    # Away from hair the frame is untouched, even across its own depth step.
    np.testing.assert_array_equal(out[wall_edge], src[wall_edge])
