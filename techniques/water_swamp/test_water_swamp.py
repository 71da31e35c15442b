"""water_swamp (catalogue section 7, seed slide 102): behaviour that can fail -- swamp water is
a solid colour lit by the blurred sun-shadow mask; its blurred buffer is the mean of the
back buffer at the output's resolution over the declared scale, which the generic input path
applies (the generator assumes no scale). Validation on every target is
tests/test_catalogue.py's."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from shadergen import api
from shadergen.catalog import techniques
from shadergen.inputs import make_inputs
from shadergen.target import targets
from shadergen.testing import require_runner

TARGETS = sorted(targets())   # every backend, each skipped where its runner cannot start

SWAMP = {n: p.default for n, p in techniques()["water_swamp"].params.items()}


@pytest.mark.parametrize("backend", TARGETS)
def test_swamp_is_a_solid_colour_lit_by_the_shadow_mask(backend):
    """No extinction (slide 102): dense enough, the light from below is murk_color times the
    blurred sun-shadow mask's lighting, the same in every channel's proportion."""
    require_runner(targets()[backend].runner)
    inputs = api.default_inputs("water_swamp", (96, 64))
    inputs["reflection"] = np.zeros_like(inputs["reflection"])      # decodes to black
    murk = np.asarray([0.2, 0.3, 0.1])
    out = api.run_technique("water_swamp", inputs, SWAMP | {
        "density": 100.0, "sun_color": [0.0, 0.0, 0.0], "murk_color": murk.tolist()},
        backend)["color"][..., :3].astype(np.float64)
    deep = (inputs["surface"][..., 3] > 0) & (inputs["depth"][..., 3] > 0.5)
    assert deep.sum() > 100
    k = out[deep] / murk                                  # (1 - F) * mix(floor, 1, shadow)
    assert np.abs(k - k.mean(-1, keepdims=True)).max() < 1e-5
    assert k.max() / k.min() > 1.5                        # sun and shadow both present


def test_swamp_blur_is_the_mean_of_the_back_buffer_over_its_declared_scale():
    spec = techniques()["water_swamp"].inputs["swamp_blur"]
    n = round(1 / spec.scale)                             # 32, declared in technique.toml
    size = (3 * n, 2 * n)
    blur = make_inputs({"b": spec}, size)["b"].astype(np.float64)
    assert blur.shape == (2, 3, 4)
    full = make_inputs({"b": dataclasses.replace(spec, scale=1.0, format="float32")},
                       size)["b"].astype(np.float64)   # the same values, unreduced
    want = full.reshape(2, n, 3, n, 4).mean(axis=(1, 3))
    # float16 storage of values <= 1 (2^-11) over the float32 rounding of the unreduced ones
    assert np.abs(blur - want).max() < 1e-3
    assert np.abs(blur - full[::n, ::n]).max() > 1e-2     # and it is a blur, not a subsample
    # a scale that is not 1/n has no n x n mean: an error, never a silent guess
    with pytest.raises(ValueError, match="1/n"):
        make_inputs({"b": dataclasses.replace(spec, scale=0.3)}, size)


@pytest.mark.parametrize("backend", TARGETS)
def test_swamp_has_its_own_surface_normals(backend):
    """Slide 102, "different surface normals": the swamp ignores the ocean's wave normals
    (it has no normal input) and shades its own ripples: flat water (ripple_height 0) is a
    mirror, the ripples move the sun's glint, and a 1 % longer ripple is seen."""
    require_runner(targets()[backend].runner)
    t = techniques()["water_swamp"]
    assert "normal" not in t.inputs
    inputs = api.default_inputs("water_swamp", (96, 64))
    water = inputs["surface"][..., 3] > 0

    def run(**p):
        return api.run_technique("water_swamp", inputs, SWAMP | p, backend)["color"][
            ..., :3].astype(np.float64)
    ripples, flat = run(), run(ripple_height=0.0)
    (b,) = api.validate_technique("water_swamp", {"ripple_height": 0.0}, backends=[backend],
                                  size=(96, 64)).backends
    assert b.status == "ok", {k: m.max_abs for k, m in b.metrics.items()}
    assert np.abs(ripples - flat)[water].max() > 1e-2            # the ripples are seen
    longer = run(ripple_length=SWAMP["ripple_length"] * 1.01)
    assert np.abs(longer - ripples)[water].max() > t.tolerance.max_abs


@pytest.mark.parametrize("size", [(128, 128), (300, 200)])
def test_the_tolerance_holds_the_ripple_normal_s_worst_phase_error(size):
    """The tolerance's reason, computed: per pixel, the ripples' float32 phase error
    (7.4e-7 |w D.(x, z)| + the reduced temporal part's 2 pi 1.2e-7 + cos's 5e-8) times
    A w, summed over the octaves, through reflect (4 |dN|) into the sun lobe
    sun_color shininess (R.L)^(shininess - 1), plus the 3.5e-4 of the other terms."""
    from shadergen.reference import normalize
    from shadergen.tables.water import swamp_ripple_octaves
    from shadergen.techniques.water_swamp.reference import swamp_normal
    s = api.default_inputs("water_swamp", size)["surface"].astype(np.float64)
    water, xz = s[..., 3] > 0, s[..., [0, 2]]
    dn = np.zeros(xz.shape[:-1])
    for amp, rel, dx, dz in swamp_ripple_octaves():
        w = 2 * np.pi / (SWAMP["ripple_length"] * rel)
        dtheta = 7.4e-7 * np.abs(w * (xz[..., 0] * dx + xz[..., 1] * dz)) + 2 * np.pi * 1.2e-7
        dn += SWAMP["ripple_height"] * amp * w * (dtheta + 5e-8)
    i = normalize(s[..., :3] - np.asarray(SWAMP["eye"]))
    n = swamp_normal(xz, SWAMP)
    r = i - 2 * np.sum(n * i, -1, keepdims=True) * n
    rl = np.clip(r @ normalize(np.asarray(SWAMP["sun_dir"])), 0.0, 1.0)
    sh = SWAMP["shininess"]
    lobe = max(SWAMP["sun_color"]) * sh * rl ** (sh - 1) * 4 * dn
    assert lobe[water].max() + 3.5e-4 <= techniques()["water_swamp"].tolerance.max_abs
