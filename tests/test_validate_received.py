"""#16: validation's references compute with the float32 parameter values the shader receives
(shadergen/received.py), and a technique whose outputs reach far above 1 may declare its
tolerance relative there ([tolerance] relative = true)."""
from __future__ import annotations

import numpy as np

from shadergen import api
from shadergen.catalog import techniques
from shadergen.metrics import compare, compare_pair
from shadergen.reference import REFERENCES
from shadergen.target import targets
from shadergen.testing import require_runner
from shadergen.validate import param_values

# water_caustics's far-eye case (its test FAR) written as a user would, in decimals: the eye's
# float32 rounding (up to 2.4e-4 m at 7 km) times scale 88.9 moves the pattern by ~0.02 rad
FAR_DECIMAL = {"eye": [7340.7788, -2355.2510, -1441.1116],
               "look_at": [-4690.6133, -2173.5840, 8160.2661],
               "drift": [-32.5044, 60.7499, 0.0056, 58.3619], "scale": 88.8668,
               "time": 157.3999, "focal": 75.8363, "intensity": [15.3621, 8.4718, 0.4777],
               "extinction": [25.9209, 11.0764, 0.000637], "shore_fade": 37.1197}


def test_param_values_are_the_float32_the_shader_receives():
    v = api._variant("water_caustics", "glsl", FAR_DECIMAL)
    got = param_values(v)
    assert got["scale"] == float(np.float32(88.8668)) != 88.8668
    assert got["eye"] == [float(np.float32(c)) for c in FAR_DECIMAL["eye"]]


def test_decimal_parameters_validate_against_the_float32_reference():
    """The reference at the decimal values differs from the reference at the float32 ones by
    more than the tolerance here, so only the float32 reference can pass the shader."""
    t = techniques()["water_caustics"]
    require_runner(targets()["glsl"].runner)
    v = api._variant("water_caustics", "glsl", FAR_DECIMAL)
    decimal = {k: p.value for k, p in v.params.items()}
    inputs = api.default_inputs("water_caustics", (48, 32))
    apart = np.abs(REFERENCES["water_caustics"](inputs, decimal)["color"]
                   - REFERENCES["water_caustics"](inputs, param_values(v))["color"]).max()
    assert apart > t.tolerance.max_abs     # 1.9e-3: a decimal reference would fail the shader
    res = api.validate_technique("water_caustics", FAR_DECIMAL, ["glsl"], size=(48, 32))
    assert res.backends[0].status == "ok", res.backends[0].metrics["color"].max_abs


def test_relative_tolerance_scales_errors_above_one_only():
    ref = np.array([[[0.5, 1.0, 100.0, 1e4]]])
    got = ref + np.array([[[4e-6, 4e-6, 4e-4, 4e-2]]])     # 4e-6 relative in every channel
    assert compare(got, ref, 5e-6, relative=True).ok
    absolute = compare(got, ref, 5e-6)
    assert not absolute.ok
    # below 1 it is the absolute error: 6e-6 at 0.5 fails either way
    worse = got + np.array([[[2e-6, 0.0, 0.0, 0.0]]])
    m = compare(worse, ref, 5e-6, relative=True)
    assert not m.ok and m.worst[2] == 0 and m.relative
    assert compare_pair(got, ref, 5e-6, relative=True).over == 0.0
    assert compare_pair(got, ref, 5e-6).over > 0.0


def test_relative_is_declared_only_with_outputs_above_one():
    """relative = true is for outputs in metres or HDR; every declaration says why in its
    reason (the word 'relative' appears there)."""
    for t in techniques().values():
        if t.tolerance.relative:
            assert "relative" in t.tolerance.reason, t.name
