"""Skin (Drobot slides 49-72): the skin maps of the G-buffer scene (inputs/gbuffer.py).

- ``skin_region_map``: per-face-region specular parameters in the spirit of Weyrich et al.
  2006 ("Analysis of Human Faces using a Measurement-Based Skin Reflectance Model", whose
  per-region Torrance-Sparrow fits GPU Gems 3 ch. 14 reproduces): r = rho_s, g = roughness m,
  in regions of the skin sphere (forehead, nose, cheeks, chin); 8-bit as engines store it.
  The values are synthetic, inside the range such fits span, not Weyrich's measurements.
- ``skin_thickness_map``: a baked thickness map of the skin sphere (slide 70, "baked (xNormal)
  or done by artists"): r = thickness in metres (the sphere's chord along the view ray, our
  stand-in for a bake), a = skin mask.
"""
from __future__ import annotations

import numpy as np

from . import generator, rgba
from .gbuffer import SKIN_ID, _scene, scene_thickness

# (rho_s, m) per region: synthetic values inside the range of per-region fits (see above)
REGIONS = {"forehead": (0.20, 0.35), "nose": (0.24, 0.30), "cheeks": (0.15, 0.42),
           "chin": (0.18, 0.38), "other": (0.10, 0.50)}


@generator("skin_region_map")
def skin_region_map(w, h, rng):
    """r = rho_s, g = Beckmann roughness m per face region of the skin sphere (other objects:
    rho_s 0.1, m 0.5), plus 2 % per-pixel noise; b = region index / 4, a = 1."""
    p, _, ids, _ = _scene(w, h)
    x, y = p[..., 0], p[..., 1]
    skin = ids == SKIN_ID
    region = np.full(ids.shape, 4)
    region = np.where(skin & (y <= -0.5), 3, region)
    region = np.where(skin & (y > -0.5) & (y <= 0.45), 2, region)
    region = np.where(skin & (y > -0.5) & (y <= 0.45) & (np.abs(x) < 0.22), 1, region)
    region = np.where(skin & (y > 0.45), 0, region)
    vals = np.array(list(REGIONS.values()))[region]
    vals = vals * (1.0 + 0.02 * rng.uniform(-1, 1, vals.shape))
    return rgba(np.stack([vals[..., 0], vals[..., 1], region / 4.0], -1))


@generator("skin_thickness_map")
def skin_thickness_map(w, h, rng):
    """r = thickness of the skin sphere in metres (its chord along the view ray, 0 elsewhere),
    g, b = 0, a = skin mask (1 on the skin sphere)."""
    _, _, ids, _ = _scene(w, h)
    skin = (ids == SKIN_ID).astype(float)
    t = scene_thickness(w, h, rng)[..., 0] * skin
    return rgba(np.stack([t, np.zeros_like(t), np.zeros_like(t)], -1), skin)


# -- texture-space diffusion (slide 58; GPU Gems 3 ch. 14.4) -------------------------------

def _latlong(w, h):
    """Texel centres of the skin sphere's latitude-longitude unwrap: (longitude, latitude)."""
    u = (np.arange(w) + 0.5) / w
    v = (np.arange(h) + 0.5) / h
    uu, vv = np.meshgrid(u, v)
    return 2 * np.pi * uu - np.pi, np.pi * vv - np.pi / 2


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
    u, v = (lon + np.pi) / (2 * np.pi), (lat + np.pi / 2) / np.pi
    crease = (np.abs((u * 24) % 1 - 0.5) > 0.42) | (np.abs((v * 12) % 1 - 0.5) > 0.44)
    c = diff * np.where(crease, 0.3, 1.0)[..., None]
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
