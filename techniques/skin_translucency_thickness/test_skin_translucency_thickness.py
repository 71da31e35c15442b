"""Quick backside translucency (catalogue section 5, seed slides 70-71): it falls with the
map's thickness by Beer-Lambert, is zero lit from the front and sums the n strongest lights.
Validation on every target is covered by tests/test_catalogue.py and the example scene
(techniques/skin_ksk_specular/test_skin_ksk_specular.py)."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen.testing import require_runner
from shadergen import api
from shadergen.target import targets


@pytest.mark.parametrize("backend", sorted(targets()))
def test_quick_translucency_falls_with_thickness_by_beer_lambert(backend):
    require_runner(targets()[backend].runner)
    n = 32
    t = np.linspace(0.0, 1.5, n)
    normal = np.tile([0.0, 0.0, 1.0], (1, n, 1))
    position = np.zeros((1, n, 3))
    thickness = np.zeros((1, n, 4))
    thickness[0, :, 0], thickness[0, :, 3] = t, 1.0
    params = {"light_count": 1, "light1_pos": [0.0, 0.0, -4.0], "light1_color": [1.0, 1.0, 1.0],
              "sigma": [1.0, 2.5, 4.0], "tint": [1.0, 1.0, 1.0]}
    inputs = {"normal": normal, "position": position, "thickness": thickness}
    tq = inputs["thickness"][0, :, 0].astype(np.float16).astype(np.float64)   # float16 map
    out = api.run_technique("skin_translucency_thickness", inputs, params, backend=backend)
    o = out["translucency"][0, :, :3]
    assert np.all(np.diff(o, axis=0) < 0), backend                   # strictly decreasing
    assert np.allclose(o, np.exp(-np.outer(tq, [1.0, 2.5, 4.0])), rtol=1e-5), backend
    assert np.all(o[-1, 0] > o[-1, 1]) and o[-1, 1] > o[-1, 2]         # red gets through best
    # a light in front (N.L > 0) gives nothing: translucency is light from behind
    front = api.run_technique("skin_translucency_thickness", inputs,
                              params | {"light1_pos": [0.0, 0.0, 4.0]}, backend=backend)
    assert np.all(front["translucency"][0, :, :3] == 0.0)


def test_quick_translucency_sums_the_n_strongest_lights():
    require_runner("opencl")
    inputs = api.default_inputs("skin_translucency_thickness", (48, 32))
    outs = [api.run_technique("skin_translucency_thickness", inputs, {"light_count": k},
                              backend="opencl")["translucency"][..., :3] for k in (1, 2, 3)]
    assert np.all(outs[1] >= outs[0] - 1e-7) and np.all(outs[2] >= outs[1] - 1e-7)
    assert np.max(outs[1] - outs[0]) > 1e-2 and np.max(outs[2] - outs[1]) > 1e-2
