"""hair_light_select (seed slide 76): the two most influential lights of the list, by
irradiance at the object, on every backend; the validation's list keeps its ranks apart; the
Ward pass reads the lights the selection names."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen import api
from shadergen.target import targets
from shadergen.techniques.hair_light_select.inputs import FRAME_LIGHTS
from shadergen.techniques.hair_light_select.reference import influences
from shadergen.testing import require_runner

SIZE = (96, 64)


def test_the_validation_lights_ranks_are_far_from_ties():
    """The choice is discrete: at the default centre ranks 1-2 and 2-3 differ by > 1 %, far
    beyond float32 error, so every backend must pick the same two."""
    lights = api.default_inputs("hair_light_select", SIZE)["lights"]
    f = np.sort(influences(lights, (0.0, 0.0, 0.55), len(FRAME_LIGHTS)))[::-1]
    assert (f[0] - f[1]) / f[0] > 1e-2 and (f[1] - f[2]) / f[1] > 1e-2


@pytest.mark.parametrize("backend", sorted(targets()))
def test_the_nearest_brightest_lights_win(backend):
    """Moving the object next to light 2 makes it the most influential; a brighter copy of a
    light beats it at the same distance; ties go to the lower index."""
    require_runner(targets()[backend].runner)
    inp = dict(api.default_inputs("hair_light_select", SIZE))
    hair = inp["normal"][..., 3] > 0
    near2 = np.array(FRAME_LIGHTS[2][0]) + (0.0, 0.0, 0.3)
    out = api.run_technique("hair_light_select", inp, {"object_centre": list(near2)},
                            backend=backend)["selection"]
    assert np.all(out[hair][:, 0] == 2) and np.all(out[~hair] == 0)
    lights = inp["lights"].copy()
    lights[0, 5] = lights[0, 2]                 # light 5 where light 2 is, twice as bright
    lights[1, 5] = 2 * lights[1, 2]
    out = api.run_technique("hair_light_select", inp | {"lights": lights},
                            {"object_centre": list(near2)}, backend=backend)["selection"]
    assert np.all(out[hair][:, :2] == (5, 2))
    lights[1, 5] = lights[1, 2]                 # an exact tie: the lower index first
    out = api.run_technique("hair_light_select", inp | {"lights": lights},
                            {"object_centre": list(near2)}, backend=backend)["selection"]
    assert np.all(out[hair][:, :2] == (2, 5))


@pytest.mark.parametrize("backend", sorted(targets()))
def test_the_ward_pass_reads_the_selected_lights(backend):
    """hair_ward_selected equals hair_ward_pass given the two selected lights as parameters,
    on the backend."""
    require_runner(targets()[backend].runner)
    inp = dict(api.default_inputs("hair_ward_selected", SIZE))
    sel = inp["selection"][0, 0]
    i1, i2 = int(sel[0]), int(sel[1])
    assert (i1, i2) != (0, 1)                   # not hair_ward_pass's default lights
    lights = inp["lights"]
    chosen = api.run_technique("hair_ward_selected", inp, backend=backend)["color"]
    given = api.run_technique("hair_ward_pass", {k: inp[k] for k in (
        "back_buffer", "normal", "position", "tangent")}, {
        "light1_pos": [float(v) for v in lights[0, i1, :3]],
        "light1_color": [float(v) for v in lights[1, i1, :3]],
        "light2_pos": [float(v) for v in lights[0, i2, :3]],
        "light2_color": [float(v) for v in lights[1, i2, :3]]}, backend=backend)["color"]
    assert np.max(np.abs(chosen - given)) < 1e-6
