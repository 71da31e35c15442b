"""water_normal_blend (seed slide 84): behaviour that can fail -- the reference's rotation is
reoriented normal mapping's formula, the maps repeat exactly (one tile further and one tile's
scroll later give the same normal on every backend), a flat detail leaves the vertex normal,
and a map read a texel off is caught. Validation on every target is tests/test_catalogue.py's."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen import api
from shadergen.catalog import techniques
from shadergen.reference import normalize
from shadergen.reference.water_normals import rotate_z_to
from shadergen.target import targets
from shadergen.testing import require_runner

TARGETS = sorted(targets())
DEFAULTS = {n: p.default for n, p in techniques()["water_normal_blend"].params.items()}
TOL = techniques()["water_normal_blend"].tolerance.max_abs


def test_the_reference_rotation_is_reoriented_normal_mapping():
    """Barre-Brisebois and Hill 2012: r = t (t.u) / t.z - u, t = n1 + z, u = n2 (-1, -1, 1)."""
    rng = np.random.default_rng(3)
    n1 = normalize(rng.normal(size=(500, 3)) * [0.6, 0.6, 0.3] + [0, 0, 1.0])
    n2 = normalize(rng.normal(size=(500, 3)) * [0.6, 0.6, 0.3] + [0, 0, 1.0])
    t, u = n1 + [0, 0, 1.0], n2 * [-1.0, -1.0, 1.0]
    rnm = t * np.sum(t * u, -1, keepdims=True) / t[:, 2:3] - u
    assert np.abs(rotate_z_to(n1, n2) - rnm).max() < 1e-12
    assert np.abs(rotate_z_to(n1, np.array([0, 0, 1.0])) - n1).max() < 1e-12


def _inputs(shift=(0.0, 0.0), size=(48, 32)):
    inp = api.default_inputs("water_normal_blend", size)
    inp = {k: v.astype(np.float64) for k, v in inp.items()}
    inp["surface"][..., 0] += shift[0]
    inp["surface"][..., 2] += shift[1]
    return inp


@pytest.mark.parametrize("backend", TARGETS)
def test_the_maps_repeat_exactly_in_space_and_time(backend):
    """Map 0 alone with a 2 m tile scrolling along +x: the surface moved by one tile along x and z, or the clock
    advanced by tile / speed, gives the same normals (the wrap is exact; only uv rounding,
    within tolerance, differs); half a tile does not."""
    require_runner(targets()[backend].runner)
    params = DEFAULTS | {"maps": 1, "tile": [2.0, 1.0, 1.0, 1.0], "speed": [0.5, 0, 0, 0],
                         "direction": [0.0] * 4}
    base = api.run_technique("water_normal_blend", _inputs(), params, backend)["normal"]
    moved = api.run_technique("water_normal_blend", _inputs((2.0, -2.0)), params,
                              backend)["normal"]
    later = api.run_technique("water_normal_blend", _inputs(),
                              params | {"time": params["time"] + 4.0}, backend)["normal"]
    half = api.run_technique("water_normal_blend", _inputs((1.0, 0.0)), params,
                             backend)["normal"]
    assert np.abs(moved - base).max() < TOL
    assert np.abs(later - base).max() < TOL
    assert np.abs(half - base).max() > 1e-2


@pytest.mark.parametrize("backend", TARGETS)
def test_a_flat_detail_leaves_the_vertex_normal(backend):
    """Strength 0 on every map: the blended normal is the vertex normal, height kept."""
    require_runner(targets()[backend].runner)
    inp = _inputs()
    out = api.run_technique("water_normal_blend", inp, DEFAULTS | {"strength": [0.0] * 4},
                            backend)["normal"]
    nv = normalize(inp["normal"][..., :3])
    assert np.abs(out[..., :3] - nv).max() < 1e-6
    assert np.array_equal(out[..., 3], inp["normal"][..., 3].astype(np.float32))


def test_a_map_read_a_texel_off_fails_the_tolerance():
    """The reference on detail_a rolled by one texel moves the normals well past the tolerance,
    so a backend that wrapped or indexed a texel off would fail validation."""
    inp = _inputs()
    ref = api.run_reference("water_normal_blend", inp, DEFAULTS)["normal"]
    inp["detail_a"] = np.roll(inp["detail_a"], 1, axis=1)
    off = api.run_reference("water_normal_blend", inp, DEFAULTS)["normal"]
    assert np.abs(off - ref).max() > 30 * TOL


@pytest.mark.parametrize("backend", TARGETS)
def test_the_scroll_is_exact_at_the_end_of_the_time_range(backend):
    """Maps at 100 m/s on 1 m tiles at t = 600 s (6e4 tiles of scroll, along +x and +z, so
    the direction's cos/sin are exact): within a tenth of the tolerance of the float64
    reference (600x the tolerance before the scroll was reduced modulo the tile)."""
    require_runner(targets()[backend].runner)
    params = DEFAULTS | {"time": 600.0, "speed": [100.0] * 4, "strength": [4.0] * 4,
                         "direction": [0.0, 1.5707963705062866, 0.0, 0.0], "tile": [1.0] * 4}
    inp = _inputs()
    ref = api.run_reference("water_normal_blend", inp, params)["normal"]
    got = api.run_technique("water_normal_blend", inp, params, backend)["normal"]
    assert np.abs(got - ref).max() < 0.1 * TOL
