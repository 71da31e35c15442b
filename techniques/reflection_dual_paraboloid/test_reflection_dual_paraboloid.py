"""reflection_dual_paraboloid (catalogue section 3, seed slide 29): the environment maps'
generator and the lookup agree."""
from __future__ import annotations

import numpy as np

from shadergen.reference import texture


def test_dual_paraboloid_maps_and_lookup_agree():
    """The generator stores at each texel the direction the lookup maps back to that texel."""
    from shadergen.techniques.reflection_dual_paraboloid.inputs import paraboloid_direction
    w = h = 16
    for front in (True, False):
        d = paraboloid_direction(w, h, front)
        np.testing.assert_allclose(np.linalg.norm(d, axis=-1), 1.0, atol=1e-12)
        inside = np.hypot(*np.meshgrid((np.arange(w) + 0.5) / w * 2 - 1,
                                       (np.arange(h) + 0.5) / h * 2 - 1)) < 1.0
        assert np.all(d[inside][:, 2] * (1.0 if front else -1.0) > 0.0)
        uv = d[..., :2] / (1.0 + np.abs(d[..., 2:3])) * 0.5 + 0.5
        np.testing.assert_allclose(uv[inside], texture.pixel_uv(h, w)[inside], atol=1e-12)
