"""semi_checker_light (slides 39-40): validation of the example on both of its targets, and
that the lighting goes exactly where the G-buffer pass wrote the surface."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen.api import default_inputs
from shadergen.target import targets
from shadergen.testing import assert_example_validates, run_on


@pytest.mark.parametrize("backend", ("glsl", "opencl"))
def test_validation_passes(backend):
    assert_example_validates("semi_transparent.sg", "semi_checker_light", backend)


@pytest.mark.parametrize("backend", sorted(targets()))
def test_the_surface_is_lit_where_written_and_the_background_kept_elsewhere(backend):
    inputs = {k: np.array(v) for k, v in default_inputs("semi_checker_light", (16, 12)).items()}
    inputs["background"][...] = np.array([0.2, 0.3, 0.4, 1.0], np.float32)
    out = run_on("semi_checker_light", inputs, {}, backend)["accum"]
    written = inputs["albedo"][..., 0] >= 0.5
    assert written.any() and (~written).any()
    kept = np.float16([0.2, 0.3, 0.4]).astype(np.float32)    # the background is float16
    assert (out[~written, :3] == kept).all()
    assert (out[written, 0] >= 0.1 - 1e-6).all()          # at least the ambient term
