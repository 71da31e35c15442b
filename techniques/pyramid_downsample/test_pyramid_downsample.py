"""pyramid_downsample (catalogue section 3, seed slides 29, 48): a pyramid level halves the size
and keeps the mean brightness, and the pyramid inputs every glossy/translucent technique reads
are what this stage produces."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen.testing import require_runner
from shadergen import api
from shadergen.catalog import techniques
from shadergen.inputs import make_inputs, quantize
from shadergen.target import targets


@pytest.mark.parametrize("backend", sorted(targets()))
@pytest.mark.parametrize("tent", [True, False])
def test_pyramid_level_halves_size_and_keeps_mean_brightness(backend, tent):
    require_runner(targets()[backend].runner)
    rng = np.random.default_rng(7)
    src = quantize(rng.uniform(0.0, 1.0, (48, 80, 4)), "float16")
    out = api.run_technique("pyramid_downsample", {"source": src}, {"tent": tent},
                            backend)["level"]
    assert out.shape == (24, 40, 4)
    np.testing.assert_allclose(out[..., :3].mean(axis=(0, 1)), src[..., :3].mean(axis=(0, 1)),
                               atol=1e-6)
    # A blur, not a decimation: iid noise loses variance (2x2 box: 1/4; tent: 25/256).
    ratio = out[..., :3].var() / src[..., :3].var()
    assert ratio < (0.3 if not tent else 0.15)


@pytest.mark.parametrize("backend", sorted(targets()))
def test_the_pyramid_inputs_are_what_the_pyramid_stage_produces(backend):
    """The levels every glossy/translucent technique reads (pyramid_level1) are the
    pyramid_downsample pass applied to the back buffer -- built once, shared."""
    require_runner(targets()[backend].runner)
    users = [t for t in techniques().values() if "level1" in t.inputs]
    assert {t.name for t in users} >= {"glass_fresnel", "reflection_spheremap",
                                       "translucency_lerp"}
    assert all(t.inputs["level1"].kind == "pyramid_level1" for t in users)
    w, h = 48, 32
    gpu = api.run_technique("pyramid_downsample", None, {"tent": True}, backend, size=(w, h))
    level1 = make_inputs({"l": users[0].inputs["level1"]}, (2 * w, 2 * h))["l"]
    # level1 is declared at scale 0.5 of a 2w x 2h output, i.e. w x h; both stored float16.
    np.testing.assert_allclose(quantize(gpu["level"], "float16"), level1, atol=1e-3)
