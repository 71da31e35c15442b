"""water_ns_advect (seed slide 84): behaviour that can fail, on every backend -- the
semi-Lagrangian step carries a linear field exactly (bilinear sampling is exact on it), the
grid follows the camera (one cell of camera motion shifts the field one texel), each splash
adds its object's velocity at its centre and pushes water outward around it. Validation on
the default inputs is tests/test_catalogue.py's; the chain runs in the frame."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen import api
from shadergen.catalog import techniques
from shadergen.target import targets
from shadergen.testing import require_runner

TARGETS = sorted(targets())
DEFAULTS = {n: p.default for n, p in techniques()["water_ns_advect"].params.items()}
W, H = 40, 32


def _run(backend, prev, splats, **params):
    require_runner(targets()[backend].runner)
    inputs = {"prev": prev, "splats": splats}
    out = api.run_technique("water_ns_advect", inputs, DEFAULTS | params, backend)["state"]
    ref = api.run_reference("water_ns_advect", inputs, DEFAULTS | params)["state"]
    assert np.abs(out - ref).max() <= 2e-5            # the technique's tolerance
    return out.astype(np.float64)


@pytest.mark.parametrize("backend", TARGETS)
def test_a_linear_field_is_carried_exactly(backend):
    """prev = (a + b x, 0) along x (x the texel centre): the backtrace x - dt u / cell lands
    inside the grid, where bilinear sampling of a linear field is exact, so
    u' = exp(-damping dt) (a + b (x - dt u(x) / cell)) -- checked away from the clamped edge."""
    x = np.arange(W) + 0.5
    prev = np.zeros((H, W, 4))
    prev[..., 0] = 0.5 + 0.05 * x
    out = _run(backend, prev, np.zeros((H, W, 4)), splat_count=0, dt=0.1, damping=0.5,
               extent=20.0)
    cell = 20.0 / W
    want = np.exp(-0.05) * (0.5 + 0.05 * (x - 0.1 * (0.5 + 0.05 * x) / cell))
    assert np.abs(out[:, 2:-2, 0] - want[2:-2]).max() < 1e-5
    assert np.abs(out[..., 1:]).max() == 0.0


@pytest.mark.parametrize("backend", TARGETS)
def test_the_grid_follows_the_camera(backend):
    """camera_motion of one cell along z reads the field one texel row further: with dt = 0
    (no backtrace) the output is prev shifted by a row, the last row clamped."""
    rng = np.random.default_rng(5)
    prev = np.zeros((H, W, 4))
    prev[..., :2] = rng.uniform(-1, 1, (H, W, 2))
    out = _run(backend, prev, np.zeros((H, W, 4)), splat_count=0, dt=0.0, extent=16.0,
               camera_motion=[0.0, 16.0 / H])
    assert np.abs(out[:-1, :, :2] - prev[1:, :, :2]).max() < 1e-6
    assert np.abs(out[-1, :, :2] - prev[-1, :, :2]).max() < 1e-6


@pytest.mark.parametrize("backend", TARGETS)
def test_a_splash_adds_its_velocity_and_pushes_outward(backend):
    """One object at a cell centre on a still grid: the centre gets exactly its velocity;
    around it the push points away from the centre, exp(-1) of plunge at one radius."""
    extent, eye = 16.0, [0.0, 3.0, 4.0]
    cell = extent / W
    ci, cj = 10, 12                                     # the cell under the object
    c = (eye[0] + (ci + 0.5 - W / 2) * cell, eye[2] + (cj + 0.5 - H / 2) * extent / H)
    splats = np.zeros((H, W, 4))
    r = 4 * cell
    splats[0, 0] = (c[0], c[1], r, 0.7)
    splats[1, 0, :2] = (0.3, -0.2)
    out = _run(backend, np.zeros((H, W, 4)), splats, splat_count=1, extent=extent, eye=eye)
    assert np.abs(out[cj, ci, :2] - (0.3, -0.2)).max() < 1e-6
    right = out[cj, ci + 4, :2] - np.array([0.3, -0.2]) * np.exp(-1.0)   # one radius along +x
    assert abs(right[0] - 0.7 * np.exp(-1.0)) < 1e-5 and abs(right[1]) < 1e-6
