"""The public Python API: run a technique on given arrays on a chosen backend, get the
outputs and the reference back; the same inputs reach both."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen.testing import EXAMPLES, require_runner
from shadergen import api
from shadergen.errors import ShadergenError
from shadergen.runners import BackendUnavailable

T = "skin_oily_blinn_phong"


@pytest.mark.parametrize("backend", ["glsl", "opencl"])
def test_run_technique_on_given_arrays_matches_the_reference(backend):
    require_runner(backend)
    inputs = api.default_inputs(T, size=(40, 24), seed=5)
    params = {"f0": 0.04, "intensity": 0.5, "light_pos": [1.0, 2.0, 3.0]}
    out = api.run_technique(T, inputs, params, backend=backend)
    ref = api.run_reference(T, inputs, params)
    assert out["specular"].shape == (24, 40, 4) and out["specular"].dtype == np.float32
    m = api.compare(out["specular"], ref["specular"], 1e-5)
    assert m.ok, m
    default = api.run_reference(T, inputs)                # parameters matter
    assert not api.compare(out["specular"], default["specular"], 1e-5).ok


def test_user_arrays_are_completed_and_quantized_like_validation():
    inputs = api.default_inputs(T, size=(8, 6))
    rgb = {k: v[..., :3] for k, v in inputs.items()}      # (H, W, 3): alpha is filled with 1
    rough = dict(rgb, specular_map=rgb["specular_map"] + 0.001)   # off the 8-bit grid
    prepared, size = api.prepare_inputs(T, rough)
    assert size == (8, 6)
    assert all(a.shape == (6, 8, 4) and a.dtype == np.float32 for a in prepared.values())
    assert (prepared["normal"][..., 3] == 1).all()
    s = prepared["specular_map"][..., :2] * 255
    assert np.abs(s - s.round()).max() < 1e-4             # declared unorm8: on the grid
    a = api.run_reference(T, rough)["specular"]
    b = api.run_reference(T, prepared)["specular"]
    assert np.array_equal(a, b)                           # the reference sees the same values


def test_both_backends_agree_on_user_arrays():
    require_runner("glsl"), require_runner("opencl")
    rng = np.random.default_rng(2)
    inputs = api.default_inputs(T, size=(16, 16))
    inputs["specular_map"] = rng.uniform(0, 1, (16, 16, 4))
    g = api.run_technique(T, inputs, backend="glsl")["specular"]
    c = api.run_technique(T, inputs, backend="opencl")["specular"]
    assert api.compare(g, c, 1e-5).ok


@pytest.mark.parametrize("call,message", [
    (lambda: api.run_technique("nope"), "unknown technique"),
    (lambda: api.run_technique(T, backend="metal"), "unknown backend"),
    (lambda: api.run_technique(T, params={"f00": 1}), "no parameter"),
    (lambda: api.run_reference(T, {"normal": np.zeros((4, 4, 4))}), "missing"),
    (lambda: api.prepare_inputs(T, {k: np.zeros((4, 4, 4)) for k in ("normal", "position")}
                                | {"specular_map": np.zeros((5, 4, 4))}), "expected 4x4"),
    (lambda: api.prepare_inputs(T, {k: np.zeros((4, 4, 5)) for k in
                                    ("normal", "position", "specular_map")}), "shape"),
])
def test_mistakes_are_diagnostics_not_tracebacks(call, message):
    with pytest.raises(ShadergenError, match=message):
        call()


def test_a_chosen_device_that_is_missing_raises_backend_unavailable():
    require_runner("opencl")
    with pytest.raises(BackendUnavailable):
        api.run_technique(T, size=(8, 8), backend="opencl", device="no-such-platform")


def test_validate_technique_and_validate_file():
    require_runner("glsl"), require_runner("opencl")
    case = api.validate_technique(T, {"f0": 0.05}, backends=["glsl", "opencl"], size=(24, 24))
    assert case.ok and [b.target for b in case.backends] == ["glsl", "opencl"]
    assert set(case.cross) == {"glsl~opencl:specular"}
    report = api.validate_file(EXAMPLES / "skin.sg", backends=["opencl"], size=(16, 16))
    assert report.ok and report.ran == 1
