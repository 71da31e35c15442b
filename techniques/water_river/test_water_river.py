"""water_river (catalogue section 7, seed slide 106): behaviour that can fail -- the surface
texture moves along the path's flow by velocity x phase x cycle, the foam follows the path's
amount, speed and curvature, and the tolerance holds the phase error's worst alignment.
Validation on every target is tests/test_catalogue.py's; the river material (this pass
feeding water_surface) is in examples/water.sg and the frame."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen import api
from shadergen.catalog import techniques
from shadergen.target import targets
from shadergen.testing import require_runner

TARGETS = sorted(targets())   # every backend, each skipped where its runner cannot start
RIVER = {n: p.default for n, p in techniques()["water_river"].params.items()}


def _strip(v=(1.0, 0.0), n=600, step=0.05):
    """A 4-row strip of water along x (x = i step), uniform flow v, no foam, no curvature."""
    x = step * np.arange(n)[None, :].repeat(4, 0)
    z = np.linspace(0.0, 0.3, 4)[:, None].repeat(n, 1)
    surface = np.stack([x, np.zeros_like(x), z, np.ones_like(x)], -1)
    flow = np.broadcast_to([v[0], v[1], 0.0, 0.0], surface.shape).copy()
    return {"surface": surface.astype(np.float32), "river_flow": flow.astype(np.float32)}


@pytest.mark.parametrize("backend", TARGETS)
def test_the_texture_moves_along_the_flow(backend):
    """Half-way through a cycle only phase 0 shows (weight 1), moved v * cycle / 2: at
    (t, cycle) = (50 s, 100 s) it has moved 50 m along +x, at (25 s, 50 s) 25 m, so the
    first picture is the second shifted 25 m (500 pixels) downstream; upstream it is not."""
    require_runner(targets()[backend].runner)
    inp = _strip()

    def normal(**p):
        return api.run_technique("water_river", inp, RIVER | p, backend)["normal"].astype(
            np.float64)
    a, b = normal(time=50.0, cycle=100.0), normal(time=25.0, cycle=50.0)
    assert np.abs(a[:, 500:] - b[:, :100]).max() < 1e-4           # moved downstream
    assert np.abs(a[:, :100] - b[:, 500:]).max() > 1e-2           # not upstream
    assert np.abs(a - b).max() > 1e-2                             # and it did move
    still = _strip(v=(0.0, 0.0))
    s1 = api.run_technique("water_river", still, RIVER | {"time": 3.0}, backend)["normal"]
    s2 = api.run_technique("water_river", still, RIVER | {"time": 7.9}, backend)["normal"]
    assert np.abs(s1 - s2).max() < 1e-6                           # no flow, no motion


@pytest.mark.parametrize("backend", TARGETS)
def test_foam_follows_the_path_s_amount_speed_and_curvature(backend):
    require_runner(targets()[backend].runner)
    inp = api.default_inputs("water_river", (96, 64))
    water = inp["surface"][..., 3] > 0

    def foam(**p):
        return api.run_technique("water_river", inp, RIVER | p, backend)["foam"][..., 0]
    base, straight = foam(), foam(bend_foam=0.0)
    assert np.all(base[water] >= straight[water] - 1e-6)          # bends add foam
    assert (base[water] - straight[water]).max() > 1e-2
    fast = foam(foam_speed=0.5)                                   # whipped up at lower speed
    assert np.all(fast[water] >= base[water] - 1e-6) and (fast - base)[water].max() > 1e-2
    none = dict(inp, river_flow=inp["river_flow"] * [1.0, 1.0, 0.0, 1.0])
    assert np.abs(api.run_technique("water_river", none, RIVER, backend)["foam"][..., 0]
                  ).max() == 0.0                                  # no amount, no foam


@pytest.mark.parametrize("size", [(128, 128), (300, 200)])
def test_the_tolerance_holds_the_phase_error_s_worst_alignment(size):
    """The tolerance's reason, computed per pixel: each octave's float32 phase errs by
    ~6 ULP (7.4e-7 |w D.u|, u = P.xz - v phase cycle, water_gerstner's chain) plus cos/sin's
    5e-8; the normal moves by sum A w dtheta (normalizing a near-flat (-s, 1, -s) changes
    it by at most |ds|), the foam by amount * sum A dtheta / (3.7 ripple_height)."""
    from shadergen.tables.water import swamp_ripple_octaves
    inp = api.default_inputs("water_river", size)
    s = inp["surface"].astype(np.float64)
    v = inp["river_flow"][..., :2].astype(np.float64)
    water = s[..., 3] > 0
    u = np.abs(s[..., [0, 2]]) + np.abs(v) * RIVER["cycle"]         # |u| per axis, worst phase
    dn = dh = np.zeros(water.shape)
    for amp, rel, dx, dz in swamp_ripple_octaves():
        w = 2 * np.pi / (RIVER["ripple_length"] * rel)
        dtheta = 7.4e-7 * w * (u[..., 0] * abs(dx) + u[..., 1] * abs(dz)) + 5e-8
        a = RIVER["ripple_height"] * amp
        dn, dh = dn + a * w * dtheta, dh + a * dtheta
    foam = dh / (3.7 * RIVER["ripple_height"]) + 1e-6            # + the amount's few ULP
    tol = techniques()["water_river"].tolerance.max_abs
    assert dn[water].max() <= tol and foam[water].max() <= tol, (dn.max(), foam.max())
