"""skin_tsd_irradiance's input: the skin sphere's latitude-longitude unwrap as a texture of
world normals, with the fine creases of skin_texture_irradiance as a cavity term."""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator
from shadergen.techniques.skin_sss_texture_blur.inputs import _latlong, creases


@generator("skin_texture_normal")
def skin_texture_normal(w, h, rng):
    """rgb = unit normal of the unit sphere at texel (u, v) = (longitude, latitude), a = 0.3
    in the creases (every 1/24 of u and 1/12 of v), else 1."""
    lon, lat = _latlong(w, h)
    n = np.stack([np.cos(lat) * np.sin(lon), np.sin(lat), np.cos(lat) * np.cos(lon)], -1)
    return np.concatenate([n, np.where(creases(lon, lat), 0.3, 1.0)[..., None]],
                          -1).astype(np.float32)
