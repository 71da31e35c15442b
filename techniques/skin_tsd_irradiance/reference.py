"""skin_tsd_irradiance (slide 58; GPU Gems 3 ch. 14.4), numpy float64 from the formula:
E = (max(N.L, 0) light_color + ambient) cavity, a = 0."""
from __future__ import annotations

import numpy as np

from shadergen.reference import normalize, reference


@reference("skin_tsd_irradiance")
def skin_tsd_irradiance(inputs: dict, params: dict) -> dict:
    t = inputs["texture_normal"].astype(np.float64)
    l = np.asarray(params["light_dir"], np.float64)
    ndl = np.maximum(t[..., :3] @ normalize(l), 0.0)[..., None]    # zero for a zero light_dir
    e = (ndl * np.asarray(params["light_color"]) + np.asarray(params["ambient"])) * t[..., 3:4]
    return {"irradiance": np.concatenate([e, np.zeros_like(e[..., :1])], -1)}
