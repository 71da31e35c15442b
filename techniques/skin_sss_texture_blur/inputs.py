"""Texture-space diffusion's inputs (slide 58; GPU Gems 3 ch. 14.4): the skin sphere's
texture-space irradiance and the stretch map of its latitude-longitude unwrap."""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator, rgba


def _latlong(w, h):
    """Texel centres of the skin sphere's latitude-longitude unwrap: (longitude, latitude)."""
    u = (np.arange(w) + 0.5) / w
    v = (np.arange(h) + 0.5) / h
    uu, vv = np.meshgrid(u, v)
    return 2 * np.pi * uu - np.pi, np.pi * vv - np.pi / 2


def creases(lon, lat):
    """The unwrap's fine dark creases, every 1/24 of u and 1/12 of v."""
    u, v = (lon + np.pi) / (2 * np.pi), (lat + np.pi / 2) / np.pi
    return (np.abs((u * 24) % 1 - 0.5) > 0.42) | (np.abs((v * 12) % 1 - 0.5) > 0.44)


@generator("skin_texture_irradiance")
def skin_texture_irradiance(w, h, rng):
    """Texture-space irradiance of the unit skin sphere (slide 58, "create object light buffer
    in texture space"): u = longitude, v = latitude; rgb = diffuse light from the G-buffer
    scene's white light with fine dark creases every 1/24 of u and 1/12 of v (what the
    diffusion must soften) and 2 % noise, a = 1."""
    lon, lat = _latlong(w, h)
    n = np.stack([np.cos(lat) * np.sin(lon), np.sin(lat), np.cos(lat) * np.cos(lon)], -1)
    l = np.array([2.0, 3.0, 4.0]) / np.linalg.norm([2.0, 3.0, 4.0])
    diff = np.maximum(n @ l, 0.0)[..., None] * np.array([1.0, 0.95, 0.9]) + 0.05
    c = diff * np.where(creases(lon, lat), 0.3, 1.0)[..., None]
    c = c * (1 + 0.02 * rng.uniform(-1, 1, c.shape))
    return rgba(c)


@generator("skin_stretch_map")
def skin_stretch_map(w, h, rng):
    """Stretch map of that unwrap (GPU Gems 3 ch. 14.4.2): texture units per metre of surface
    along u and v for the unit sphere, r = 1 / (2 pi cos(lat)) (cos clamped at 0.05 near the
    poles), g = 1 / pi; b = 0, a = 1."""
    _, lat = _latlong(w, h)
    su = 1.0 / (2 * np.pi * np.maximum(np.cos(lat), 0.05))
    return rgba(np.stack([su, np.full_like(su, 1.0 / np.pi), np.zeros_like(su)], -1))
