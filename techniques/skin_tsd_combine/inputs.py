"""skin_tsd_combine's input: the texture coordinates of the G-buffer scene's skin sphere, in
the latitude-longitude unwrap that skin_texture_normal / skin_texture_irradiance hold."""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator
from shadergen.inputs.gbuffer import SKIN_ID, SPHERES, _scene


@generator("skin_sphere_uv")
def skin_sphere_uv(w, h, rng):
    """rg = (u, v) = ((lon + pi) / 2 pi, (lat + pi / 2) / pi) of the skin sphere's surface
    normal n = (cos lat sin lon, sin lat, cos lat cos lon); b = 1 on the skin sphere; 0
    elsewhere; a = 1."""
    p, _, ids, _ = _scene(w, h)
    centre = next(c for i, c, _ in SPHERES if i == SKIN_ID)
    n = p - centre
    n = n / np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-12)
    lon = np.arctan2(n[..., 0], n[..., 2])
    lat = np.arcsin(np.clip(n[..., 1], -1.0, 1.0))
    skin = ids == SKIN_ID
    u = np.where(skin, (lon + np.pi) / (2 * np.pi), 0.0)
    v = np.where(skin, (lat + np.pi / 2) / np.pi, 0.0)
    return np.stack([u, v, skin.astype(float), np.ones_like(u)], -1).astype(np.float32)
