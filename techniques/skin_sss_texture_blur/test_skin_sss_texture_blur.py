"""Texture-space diffusion (catalogue section 5, seed slide 58): the blur curve is GPU Gems 3
listing 14-5's, renormalised; the step acts along its axis only and widens with the stretch map.
Validation on every target is covered by tests/test_catalogue.py and the example scene
(techniques/skin_ksk_specular/test_skin_ksk_specular.py)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from shadergen.testing import require_runner
from shadergen import api
from shadergen.target import targets


def test_the_blur_curve_is_gpu_gems_listing_14_5s_renormalised():
    from shadergen.tables.skin import gauss_bins
    c = gauss_bins()
    assert np.allclose(np.round(np.array(c) * 0.99953, 3), [0.006, 0.061, 0.242, 0.383, 0.242, 0.061, 0.006])
    assert math.isclose(sum(c), 1.0, abs_tol=1e-12) and c == c[::-1]


def _tsd_inputs(irr, stretch_u=0.5, stretch_v=0.5):
    h, w = irr.shape[:2]
    st = np.zeros((h, w, 4))
    st[..., 0], st[..., 1] = stretch_u, stretch_v
    return {"irradiance": irr, "stretch": st}


@pytest.mark.parametrize("backend", sorted(targets()))
def test_texture_blur_acts_along_its_axis_only_and_widens_with_stretch(backend):
    """A horizontal crease (a row) is untouched by the u pass and spread by the v pass; a
    larger stretch (texture units per metre, e.g. near a pole) spreads over more texels."""
    require_runner(targets()[backend].runner)
    h, w = 32, 40
    irr = np.full((h, w, 3), 0.75)
    irr[16] = 0.25
    params = {"variance": 4.0, "world_per_mm": 0.05}          # sigma = 2 mm = 0.1 m
    inp = _tsd_inputs(irr)
    u = api.run_technique("skin_sss_texture_blur", inp, params | {"vertical": False},
                          backend=backend)
    v = api.run_technique("skin_sss_texture_blur", inp, params | {"vertical": True},
                          backend=backend)
    assert np.allclose(u["blurred"][..., :3], irr, atol=1e-6), backend
    col = v["blurred"][:, 20, 0]
    assert col[16] > 0.3 and col[14] < 0.75 - 1e-3 and np.allclose(col[:8], 0.75, atol=1e-6)
    assert math.isclose(float(np.sum(0.75 - col)), 0.5, rel_tol=1e-3)         # energy kept
    wide = api.run_technique("skin_sss_texture_blur", _tsd_inputs(irr, stretch_v=1.0),
                             params | {"vertical": True}, backend=backend)["blurred"][:, 20, 0]
    spread = lambda c: float(np.sum((0.75 - c) * (np.arange(h) - 16) ** 2) / np.sum(0.75 - c))
    assert 3.0 < spread(wide) / spread(col) < 5.0                    # twice the sigma in texels
