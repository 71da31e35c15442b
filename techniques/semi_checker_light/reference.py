"""semi_checker_light's float64 reference (slides 39-40): Blinn-Phong of the checkerboard
G-buffer where the surface was written, the shaded opaque scene elsewhere."""
from __future__ import annotations

import numpy as np

from shadergen.reference import dot, normalize, reference
from shadergen.reference.semi_layers import f64


@reference("semi_checker_light")
def semi_checker_light(inputs: dict, params: dict) -> dict:
    a, nb, bg = f64(inputs["albedo"]), f64(inputs["normal"]), f64(inputs["background"])
    n = normalize(nb[..., :3] * 2.0 - 1.0)
    l = normalize(np.asarray(params["light_dir"], np.float64))    # zero for a zero light_dir
    hv = normalize(l + [0.0, 0.0, 1.0])
    n_l = np.maximum(dot(n, l), 0.0)[..., None]
    n_h = np.maximum(dot(n, hv), 0.0)[..., None]
    lit = a[..., :3] * (params["ambient"] + n_l) + a[..., 3:4] * n_h ** params["shininess"]
    accum = np.where(a[..., :1] >= 0.5, lit, bg[..., :3])
    return {"accum": np.concatenate([accum, np.ones(accum.shape[:2] + (1,))], -1)}
