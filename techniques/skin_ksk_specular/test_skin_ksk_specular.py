"""Skin specular models (catalogue section 5, seed slides 53-57): KSK and Cook-Torrance against
their closed forms (written here with acos/tan, as the sources do) and zero where they must be;
the two are different models and read the region map. The example scene of the rest of section
5 (examples/skin_extra.sg, all ten techniques) is validated here on every target it declares;
each technique's validation on every target is covered by tests/test_catalogue.py too."""
from __future__ import annotations

import math

import numpy as np
import pytest

from shadergen.testing import EXAMPLES, require_runner
from shadergen import api
from shadergen.target import targets

TECHNIQUES = ["skin_ksk_specular", "skin_cook_torrance", "skin_sss_premask", "skin_sss_screen",
              "skin_sss_texture_blur", "skin_tsd_irradiance", "skin_tsd_blur", "skin_tsd_combine",
              "skin_translucency_thickness", "skin_translucency_shadow"]


def test_the_example_scene_validates_on_every_target():
    for b in ("glsl", "glsl_es", "opencl"):
        require_runner(b)
    report = api.validate_file(EXAMPLES / "skin_extra.sg")
    assert report.ok, report.failures
    assert sorted({c.technique for c in report.cases}) == sorted(TECHNIQUES)
    assert all(b.status == "ok" for c in report.cases for b in c.backends)


# -- specular: closed forms -------------------------------------------------------------------

def _fan(n=64, span=170.0):
    """One row of pixels at the origin, normals swept through `span` degrees in the x-z plane
    (about the view direction +z), so N.L runs through positive and negative values."""
    a = np.radians(np.linspace(-span / 2, span / 2, n))
    normal = np.stack([np.sin(a), 0.3 * np.ones_like(a), np.cos(a)], -1)
    normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
    return normal[None], np.zeros((1, n, 3))


def _gems_ksk(N, L, V, rho_s, m, f0=0.028):
    """GPU Gems 3 listing 14-2 literally: alpha = acos(N.H), tan, pow."""
    ndotl = float(N @ L)
    if ndotl <= 0:
        return 0.0
    h = L + V
    H = h / np.linalg.norm(h)
    ndoth = float(N @ H)
    ta = math.tan(math.acos(ndoth))
    ph = math.exp(-ta * ta / (m * m)) / (m * m * ndoth ** 4)
    base = 1.0 - float(V @ H)
    f = base ** 5 + f0 * (1.0 - base ** 5)
    return ndotl * rho_s * max(ph * f / float(h @ h), 0.0)


def _cook_torrance(N, L, V, rho_s, m, f0=0.028):
    """Cook & Torrance 1982: R = F D G / (pi N.L N.V), D = exp(-(tan a / m)^2) / (m^2 cos^4 a)."""
    nl, nv = float(N @ L), float(N @ V)
    if nl <= 0 or nv <= 0:
        return 0.0
    H = (L + V) / np.linalg.norm(L + V)
    nh, vh = float(N @ H), float(V @ H)
    a = math.acos(nh)
    d = math.exp(-(math.tan(a) / m) ** 2) / (m * m * math.cos(a) ** 4)
    g = min(1.0, 2 * nh * nv / vh, 2 * nh * nl / vh)
    f = f0 + (1 - f0) * (1 - vh) ** 5
    return rho_s * f * d * g / (math.pi * nl * nv) * nl


@pytest.mark.parametrize("backend", sorted(targets()))
@pytest.mark.parametrize("technique,closed_form", [("skin_ksk_specular", _gems_ksk),
                                                   ("skin_cook_torrance", _cook_torrance)])
@pytest.mark.parametrize("m", [0.15, 0.3, 0.6])
def test_specular_matches_the_closed_form_and_is_zero_facing_away(technique, closed_form, m,
                                                                  backend):
    require_runner(targets()[backend].runner)
    normal, position = _fan()
    light_pos, camera = np.array([3.0, 1.0, 2.0]), np.array([0.0, 0.0, 5.0])
    L, V = light_pos / np.linalg.norm(light_pos), camera / np.linalg.norm(camera)
    params = {"use_map": False, "rho_s": 0.2, "roughness": m, "light_color": [1.0, 1.0, 1.0],
              "light_pos": light_pos.tolist(), "camera_pos": camera.tolist()}
    want = np.array([closed_form(n, L, V, 0.2, m) for n in normal[0]])
    facing_away = normal[0] @ L <= 0
    assert facing_away.sum() >= 8 and (~facing_away).sum() >= 8     # both cases are exercised
    assert want.max() > 1e-3
    inputs = {"normal": normal, "position": position, "region_map": np.zeros((1, 64, 3))}
    got = api.run_technique(technique, inputs, params, backend=backend)["specular"][0]
    assert np.allclose(got[:, 0], want, rtol=2e-4, atol=1e-7), backend    # float32 vs float64
    assert np.all(got[facing_away, :3] == 0.0), backend


def test_ksk_and_cook_torrance_are_different_models_and_read_the_region_map():
    require_runner("opencl")
    inputs = api.default_inputs("skin_ksk_specular", (48, 32))
    ksk = api.run_technique("skin_ksk_specular", inputs, backend="opencl")["specular"]
    ct = api.run_technique("skin_cook_torrance", inputs, backend="opencl")["specular"]
    flat = api.run_technique("skin_ksk_specular", inputs, {"use_map": False},
                             backend="opencl")["specular"]
    assert np.max(np.abs(ksk - ct)) > 1e-3 and np.max(np.abs(ksk - flat)) > 1e-3
