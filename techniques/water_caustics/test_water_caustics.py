"""water_caustics (catalogue section 7, seed slide 95): behaviour that can fail -- caustics
light only the bottom under water, attenuated by extinction. Validation on every target is
tests/test_catalogue.py's."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen import api
from shadergen.catalog import techniques
from shadergen.reference.texture import pixel_uv
from shadergen.reference.water_optics import Camera
from shadergen.target import targets
from shadergen.testing import require_runner

TARGETS = sorted(targets())   # every backend, each skipped where its runner cannot start

CAUSTICS = {n: p.default for n, p in techniques()["water_caustics"].params.items()}


@pytest.mark.parametrize("backend", TARGETS)
def test_caustics_only_under_water_and_attenuated_by_extinction(backend):
    require_runner(targets()[backend].runner)
    size = (96, 64)
    inputs = api.default_inputs("water_caustics", size)
    bb = inputs["backbuffer"].astype(np.float64)
    run = lambda **p: api.run_technique("water_caustics", inputs, CAUSTICS | p,  # noqa: E731
                                        backend)["color"].astype(np.float64)
    lit, clear = run(), run(extinction=[0.0, 0.0, 0.0])
    cam = Camera(CAUSTICS, size[1], size[0])
    below = -cam.reconstruct(pixel_uv(size[1], size[0]), bb[..., 3])[..., 1]
    dry = below < -1e-3
    assert dry.sum() > 100 and np.array_equal(lit[dry], bb[dry].astype(np.float32))
    assert np.all(lit[..., :3] >= bb[..., :3] * (1 - 1e-6))       # caustics only add light
    # light = bottom * intensity * c * fade * exp(-extinction * below): the ratio to the
    # unattenuated run is the extinction alone, per channel
    gain, gain0 = lit[..., :3] / bb[..., :3] - 1.0, clear[..., :3] / bb[..., :3] - 1.0
    wet = (below > 0.3) & (gain0.min(-1) > 0.05)
    assert wet.sum() > 100
    want = np.exp(-np.asarray(CAUSTICS["extinction"]) * below[wet][:, None])
    assert np.abs(gain[wet] / gain0[wet] - want).max() < 1e-3
