"""Accurate backside translucency (catalogue section 5, seed slides 70-71): the thickness it
measures from the light's shadow map is the way through the object, and the output's
sensitivity to the map's uv stays inside the tolerance's reason.
Validation on every target is covered by tests/test_catalogue.py and the example scene
(techniques/skin_ksk_specular/test_skin_ksk_specular.py)."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen.testing import require_runner
from shadergen import api
from shadergen.catalog import techniques
from shadergen.techniques.skin_translucency_shadow import reference as sx


def _chord_exit(light, p):
    """Length of the light ray inside the unit sphere when p is its exit point."""
    d = (p - light) / np.linalg.norm(p - light, axis=-1, keepdims=True)
    b = np.sum(d * light, -1)
    disc = b * b - (light @ light - 1.0)
    return 2.0 * np.sqrt(np.maximum(disc, 0.0))


def test_accurate_translucency_measures_the_way_through_the_object():
    """On the skin sphere's far side (from the light), the thickness the shaders recover from
    their output, -ln(out / (light max(-N.L, 0))) / sigma, is the chord of the light ray
    through the sphere, to the shadow map's resolution."""
    require_runner("opencl")
    size = (128, 128)
    inputs = api.default_inputs("skin_translucency_shadow", size)
    params = {"sigma": [1.0, 1.0, 1.0], "tint": [1.0, 1.0, 1.0], "light_color": [1.0, 1.0, 1.0]}
    out = api.run_technique("skin_translucency_shadow", inputs, params,
                            backend="opencl")["translucency"][..., 0]
    n = inputs["normal"][..., :3].astype(np.float64)
    p = inputs["position"][..., :3].astype(np.float64)
    light = np.array([2.0, 3.0, 4.0])
    lv = (light - p) / np.linalg.norm(light - p, axis=-1, keepdims=True)
    back = -np.sum(n * lv, -1)
    skin = inputs["object_id"][..., 2] > 0.5
    chord = _chord_exit(light, p)
    use = skin & (back > 0.3) & (chord > 0.2)
    assert use.sum() > 100
    t = -np.log(out[use] / back[use])
    err = np.abs(t - chord[use])         # a map texel spans ~3.5 cm at the sphere
    assert np.median(err) < 0.01 and np.mean(err < 0.05) > 0.9
    assert np.all(out[~skin] == 0.0)


@pytest.mark.parametrize("size", [(48, 32), (96, 64), (128, 128), (256, 256)])
def test_shadow_translucency_sensitivity_stays_inside_its_tolerance(size):
    """What the tolerance's reason relies on: the output's change per texel of map uv times
    the uv error (2.6e-7) times the map width is below max_abs on the validation inputs."""
    t = techniques()["skin_translucency_shadow"]
    vals = {n: p.default for n, p in t.params.items()}
    inputs = api.default_inputs("skin_translucency_shadow", size)
    width = inputs["shadow_map"].shape[1]
    assert sx.shadow_sensitivity(inputs, vals) * width * 2.6e-7 <= t.tolerance.max_abs
