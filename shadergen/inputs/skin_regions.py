"""Skin (Drobot slides 49-72): the region map of the G-buffer scene (inputs/gbuffer.py) that
skin_ksk_specular and skin_cook_torrance read.

- ``skin_region_map``: per-face-region specular parameters in the spirit of Weyrich et al.
  2006 ("Analysis of Human Faces using a Measurement-Based Skin Reflectance Model", whose
  per-region Torrance-Sparrow fits GPU Gems 3 ch. 14 reproduces): r = rho_s, g = roughness m,
  in regions of the skin sphere (forehead, nose, cheeks, chin); 8-bit as engines store it.
  The values are synthetic, inside the range such fits span, not Weyrich's measurements.
"""
from __future__ import annotations

import numpy as np

from . import generator, rgba
from .gbuffer import SKIN_ID, _scene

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
