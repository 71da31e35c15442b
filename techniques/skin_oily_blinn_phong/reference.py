"""The skin oily layer's reference (seed slides 49-72)."""
from __future__ import annotations

import numpy as np

from shadergen.reference import dot, normalize, reference, rgba


@reference("skin_oily_blinn_phong")
def skin_oily_blinn_phong(inputs: dict, params: dict) -> dict:
    """Two-lobe Blinn-Phong with Schlick Fresnel (Drobot slide 53; Schlick 1994 for
    F = F0 + (1 - F0)(1 - V.H)^5; F0 = 0.028 for skin per GPU Gems 3 ch. 14)."""
    n = normalize(inputs["normal"][..., :3].astype(np.float64))
    p = inputs["position"][..., :3].astype(np.float64)
    smap = inputs["specular_map"].astype(np.float64)
    v = normalize(np.asarray(params["camera_pos"], np.float64) - p)
    l = normalize(np.asarray(params["light_pos"], np.float64) - p)
    h = normalize(l + v)
    n_l = np.maximum(dot(n, l), 0.0)
    n_h = np.maximum(dot(n, h), 0.0)
    v_h = np.maximum(dot(v, h), 0.0)
    f0 = params["f0"]
    fresnel = f0 + (1.0 - f0) * np.maximum(1.0 - v_h, 0.0) ** 5
    gloss = 0.25 + 0.75 * smap[..., 1]
    lobes = n_h ** (params["small_lobe"] * gloss) + n_h ** (params["big_lobe"] * gloss)
    s = params["intensity"] * smap[..., 0] * fresnel * lobes * n_l
    return {"specular": rgba(s[..., None] * np.asarray(params["light_color"], np.float64))}
