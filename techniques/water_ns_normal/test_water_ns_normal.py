"""water_ns_normal (seed slide 84): behaviour that can fail, on every backend -- a still grid
leaves the surface normal as it is; a pressure ramp tilts the normal by exactly its slope
near the camera, and the tilt fades out with the distance to the camera (partly tilted in between), gone past half the
grid's width ("centered at the camera position, blends away from camera"). Validation on the
default inputs is tests/test_catalogue.py's; the chain runs in the frame."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen import api
from shadergen.catalog import techniques
from shadergen.target import targets
from shadergen.testing import require_runner

TARGETS = sorted(targets())
DEFAULTS = {n: p.default for n, p in techniques()["water_ns_normal"].params.items()}
SIZE = (96, 64)


def _run(backend, velocity, **params):
    require_runner(targets()[backend].runner)
    inputs = api.default_inputs("water_ns_normal", SIZE)
    inputs["velocity"] = velocity
    out = api.run_technique("water_ns_normal", inputs, DEFAULTS | params, backend)["normal"]
    ref = api.run_reference("water_ns_normal", inputs, DEFAULTS | params)["normal"]
    assert np.abs(out - ref).max() <= 5e-5             # the technique's tolerance
    return inputs, out.astype(np.float64)


@pytest.mark.parametrize("backend", TARGETS)
def test_a_still_grid_keeps_the_surface_normal(backend):
    inputs, out = _run(backend, np.zeros((SIZE[1], SIZE[0], 4)))
    base = inputs["normal"].astype(np.float64)
    assert np.abs(out - base).max() < 1e-6


@pytest.mark.parametrize("backend", TARGETS)
def test_a_pressure_ramp_tilts_the_normal_near_the_camera_only(backend):
    """p = a x (x the texel centre along world x): the height slope is height_scale a / cell
    everywhere inside the grid, so near the camera (weight 1) N = normalize(N_s + (-s, 0, 0))
    and past extent / 2 N = N_s; in between the tilt shrinks with the distance."""
    extent, k, a = 24.0, 0.05, 2.0
    w, h = SIZE
    grid = np.zeros((h, w, 4))
    grid[..., 2] = a * (np.arange(w) + 0.5)
    inputs, out = _run(backend, grid, extent=extent, height_scale=k, fade_start=0.4)
    surf = inputs["surface"].astype(np.float64)
    base = inputs["normal"].astype(np.float64)[..., :3]
    water = surf[..., 3] > 0
    eye = np.array(DEFAULTS["eye"])[[0, 2]]
    dist = np.linalg.norm(surf[..., [0, 2]] - eye, axis=-1)
    pos = (surf[..., 0] - eye[0]) / (extent / w) + w / 2     # texel x under the point
    inner = water & (dist < 0.4 * extent / 2) & (pos > 2) & (pos < w - 2)
    outer = water & (dist > extent / 2)
    assert inner.sum() > 20 and outer.sum() > 20
    s = k * a / (extent / w)
    want = base + np.array([-s, 0.0, 0.0])
    want /= np.linalg.norm(want, axis=-1, keepdims=True)
    assert np.abs(out[inner][:, :3] - want[inner]).max() < 1e-5
    assert np.abs(out[outer][:, :3] - base[outer]).max() < 1e-6
    # in between, part of the tilt: neither the surface normal nor the full tilt
    mid = water & (dist > 0.5 * extent / 2) & (dist < 0.9 * extent / 2)
    assert mid.sum() > 20
    assert np.abs(out[mid][:, :3] - base[mid]).max(-1).min() > 1e-4
    assert np.abs(out[mid][:, :3] - want[mid]).max(-1).min() > 1e-4
