"""water_muddy (seed slide 105): behaviour that can fail -- the skybox cube's layout is
continuous over the whole sphere (the shared edge texels) and reads the sky the generator
put there; reflected rays over every face agree with the reference on every backend; the
splash grid's velocity stirs the water near the camera into mud and nowhere past the grid.
Validation on the default inputs is tests/test_catalogue.py's; the frame chains it after the
splash grid (examples/frame.sg)."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen import api
from shadergen.catalog import techniques
from shadergen.target import targets
from shadergen.testing import require_runner
from shadergen.techniques.water_muddy import reference as ref
from shadergen.techniques.water_muddy.inputs import sky, water_skybox

TARGETS = sorted(targets())
DEFAULTS = {n: p.default for n, p in techniques()["water_muddy"].params.items()}
SIZE = (96, 64)


def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def test_the_skybox_layout_reads_the_sky_and_is_continuous_across_the_faces():
    """Directions on a great circle crossing four faces and a sweep over the corners: the
    lookup follows sky(d) within bilinear interpolation's error, h^2 / 8 max|sky''| with
    texels h <= 2 / 127 apart in face units and the horizon's smoothstep (0.55 over 0.15,
    |f''| <= 150): 4.7e-3 (< 0.01), and never jumps: consecutive directions 1e-3 rad apart
    differ by what the sky changes over 1e-3 rad (slope <= ~7 per rad at the glow), not by
    a texel."""
    tex = water_skybox(6 * 128, 128, None).astype(np.float64)
    a = np.linspace(0.0, 2 * np.pi, 6284)
    for d in (np.stack([np.cos(a), np.sin(a), 0.3 + 0 * a], -1),            # +-x, +-y
              np.stack([np.cos(a), 0.7 + 0.2 * np.sin(3 * a), np.sin(a)], -1)):   # corners
        d = _unit(d)
        got = ref.skybox(tex, d)
        assert np.abs(got - sky(d)).max() < 0.01
        assert np.abs(np.diff(got, axis=0)).max() < 0.01


@pytest.mark.parametrize("backend", TARGETS)
def test_reflections_over_every_face_match_the_reference(backend):
    """Strongly tilted random normals send the reflected ray to every face of the cube,
    across their edges; the backend agrees with the reference within the tolerance."""
    require_runner(targets()[backend].runner)
    rng = np.random.default_rng(11)
    inputs = api.default_inputs("water_muddy", SIZE)
    n = _unit(rng.normal(size=SIZE[::-1] + (3,)) + np.array([0.0, 0.3, 0.0]))
    inputs["normal"][..., :3] = n
    params = DEFAULTS | {"sky_scale": 1.0}
    out = api.run_technique("water_muddy", inputs, params, backend)["color"]
    want = api.run_reference("water_muddy", inputs, params)["color"]
    assert np.abs(out - want).max() <= 1e-3
    r = inputs["surface"][..., :3] - np.array(DEFAULTS["eye"])
    i = _unit(r)
    rr = i - 2 * np.sum(n * i, -1, keepdims=True) * n
    water = inputs["surface"][..., 3] > 0
    axis = np.argmax(np.abs(rr[water]), -1) * 2 + (np.take_along_axis(
        rr[water], np.argmax(np.abs(rr[water]), -1)[:, None], -1)[:, 0] < 0)
    assert set(axis.tolist()) == set(range(6))              # every face is read


@pytest.mark.parametrize("backend", TARGETS)
def test_the_grid_velocity_stirs_the_water_near_the_camera_only(backend):
    """A uniform flow of 3 dust_speeds: within fade_start of the grid's half width the light
    from below is the swamp's (mud), past the grid nothing changes; a still grid is the
    ocean alone."""
    require_runner(targets()[backend].runner)
    inputs = api.default_inputs("water_muddy", SIZE)
    params = DEFAULTS | {"sky_scale": 0.0, "extent": 24.0, "fade_start": 0.5,
                         "dust_speed": 1.0, "murk_color": [0.4, 0.2, 0.0], "density": 50.0}
    still = dict(inputs, velocity=np.zeros_like(inputs["velocity"]))
    flow = dict(inputs, velocity=np.zeros_like(inputs["velocity"]))
    flow["velocity"][..., 0] = 3.0
    a = api.run_technique("water_muddy", still, params, backend)["color"].astype(np.float64)
    b = api.run_technique("water_muddy", flow, params, backend)["color"].astype(np.float64)
    for got, inp in ((a, still), (b, flow)):
        assert np.abs(got - api.run_reference("water_muddy", inp, params)["color"]).max() <= 1e-3
    surf = inputs["surface"].astype(np.float64)
    dist = np.linalg.norm(surf[..., [0, 2]] - np.array(DEFAULTS["eye"])[[0, 2]], axis=-1)
    water = surf[..., 3] > 0
    near = water & (dist < 0.5 * 12.0) & (inputs["depth"][..., 3] > 0.5)
    far = water & (dist > 12.0)
    assert near.sum() > 20 and far.sum() > 20
    # mud: dense murk_color (no blue), times (1 - F) at the soft edge's full weight
    assert np.all(b[near][:, 2] < 0.02) and np.all(a[near][:, 2] > 0.05)
    assert np.abs(a[far] - b[far]).max() == 0.0
