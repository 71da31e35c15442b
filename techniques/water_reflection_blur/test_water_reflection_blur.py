"""water_reflection_blur (seed slide 86): behaviour that can fail -- the blur is stronger
horizontally (an impulse spreads by the declared sigmas, x wider than y) and keeps a flat
buffer flat, on every backend; in the frame, the RGBM8 encode reads the blurred buffer, not
the engine's render, all at the talk's 512x512. Validation on the default inputs is tests/test_catalogue.py's."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen import api
from shadergen.dsl.checker import check_file
from shadergen.frame import build_frame
from shadergen.target import targets
from shadergen.testing import EXAMPLES, require_runner


@pytest.mark.parametrize("backend", sorted(targets()))
def test_the_blur_is_stronger_along_x(backend):
    """An impulse of 4 in a 0.5 buffer: its spread is the truncated Gaussians' variances,
    sum_i w_i i^2 / sum_i w_i over i in -3..3 (x) and -1..1 (y), energy kept, flat stays flat."""
    require_runner(targets()[backend].runner)
    h, w = 16, 24
    img = np.full((h, w, 4), 0.5)
    img[8, 12, :3] = 4.0
    params = {"blur_x": 1.5, "blur_y": 0.6}
    out = api.run_technique("water_reflection_blur", {"hdr": img}, params, backend)["hdr"]
    ref = api.run_reference("water_reflection_blur", {"hdr": img}, params)["hdr"]
    assert np.abs(out - ref).max() <= 3e-5
    y, x = np.mgrid[0:h, 0:w]
    bump = out[..., 0].astype(np.float64) - 0.5
    inside = (np.abs(x - 12) <= 3) & (np.abs(y - 8) <= 1)    # the kernel's footprint
    assert np.abs(bump[~inside]).max() < 1e-6
    bump = np.where(inside, bump, 0.0)                       # float rounding elsewhere
    assert abs(bump.sum() - 3.5) < 1e-4

    def var(k, s):
        g = np.exp(-k * k / (2 * s * s))
        return float((g * k * k).sum() / g.sum())
    vx = (bump * (x - 12) ** 2).sum() / bump.sum()
    vy = (bump * (y - 8) ** 2).sum() / bump.sum()
    assert vx == pytest.approx(var(np.arange(-3, 4), 1.5), rel=1e-4)
    assert vy == pytest.approx(var(np.arange(-1, 2), 0.6), rel=1e-4)
    assert vx > 4 * vy
    flat = api.run_technique("water_reflection_blur", {"hdr": np.full((h, w, 4), 0.75)},
                             params, backend)["hdr"]
    assert np.abs(flat[..., :3] - 0.75).max() < 1e-6


def test_in_the_frame_the_encode_reads_the_blurred_buffer():
    frame = build_frame(check_file(str(EXAMPLES / "frame.sg")).scene("frame"))
    passes = {p.id: p for p in frame.passes}
    for mat in ("sea", "sea_reflection"):
        blur = passes[f"{mat}.reflection_blur"]
        assert frame.resources[blur.reads["hdr"]].producer is None      # the engine's render
        assert passes[f"{mat}.reflection_encode"].reads["hdr"] == blur.writes["hdr"]
    assert passes["sea.surface"].reads["reflection"] == passes["sea.reflection_encode"].writes["rgbm"]
    # the talk's 512x512 whatever the frame's 128x128: the blur (frame_size), the render it
    # reads, and the encode reading it texel for texel; the surface samples it by uv
    for pid in ("sea.reflection_blur", "sea.reflection_encode"):
        assert passes[pid].size == (512, 512)
        for r in list(passes[pid].reads.values()) + list(passes[pid].writes.values()):
            assert frame.resources[r].size == (512, 512), r
    assert passes["sea.surface"].size is None
