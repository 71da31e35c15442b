"""hair_ward (catalogue section 6, seed slides 73, 75): Ward with alpha_x = alpha_y is the
isotropic lobe whatever the tangent. (The direction sources are tested with hair_kajiya_kay's,
techniques/hair_kajiya_kay/test_hair_kajiya_kay.py.)"""
from __future__ import annotations

import numpy as np
import pytest

from shadergen.testing import require_runner
from shadergen import api
from shadergen.target import targets
from shadergen.techniques._testing.hair_strands import ward_inputs

WARD = {"camera_pos": [0.0, 0.0, 10.0], "light_pos": [4.0, 0.0, 9.0], "rho_s": 0.25,
        "light_color": [1.0, 1.0, 1.0]}


@pytest.mark.parametrize("backend", sorted(targets()))
def test_ward_with_equal_alphas_is_isotropic(backend):
    require_runner(targets()[backend].runner)
    runs = {}
    for ang in (0.0, 0.7, 1.9):
        inp, n = ward_inputs(ang)
        for ax, ay in ((0.2, 0.2), (0.1, 0.4)):
            runs[ang, ax] = api.run_technique("hair_ward", inp, WARD | {
                "alpha_x": ax, "alpha_y": ay}, backend)["specular"][0, :, 0]
    # Equal alphas: the tangent does not matter, and it is Ward's isotropic lobe
    # rho_s exp(-tan^2 d / a^2) / (4 pi a^2) sqrt(cos i / cos r).
    for ang in (0.7, 1.9):
        np.testing.assert_allclose(runs[ang, 0.2], runs[0.0, 0.2], rtol=1e-5, atol=1e-7)
    v = np.array([0.0, 0.0, 1.0])
    l = np.array([4.0, 0.0, 9.0]) / np.linalg.norm([4.0, 0.0, 9.0])
    h = (v + l) / np.linalg.norm(v + l)
    ci, cr, ch = n[0] @ l, n[0] @ v, n[0] @ h
    iso = 0.25 * np.exp(-(1 / ch ** 2 - 1) / 0.04) / (4 * np.pi * 0.04) * np.sqrt(ci / cr)
    np.testing.assert_allclose(runs[0.0, 0.2], iso, rtol=1e-4, atol=1e-7)
    # Control: unequal alphas do depend on the tangent.
    assert np.max(np.abs(runs[0.7, 0.1] - runs[0.0, 0.1])) > 1e-2
