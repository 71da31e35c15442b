"""screen_door's inputs (Drobot slides 14-18): the alpha map and albedo of a screen-door
surface (the 2x2 ordered-dither thresholds of slide 17 are declared once, in
shadergen/tables/dither.py).
"""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator

ALPHA_BANDS = (0.0, 0.2, 0.4, 0.6, 0.9, 1.0)     # -> 0, 25, 50, 75, 100, 100 % coverage


def _grid(w, h):
    return np.meshgrid((np.arange(w) + 0.5) / w, (np.arange(h) + 0.5) / h)


@generator("transparency_simple_alpha")
def transparency_simple_alpha(w, h, rng):
    """r = alpha: six vertical bands (ALPHA_BANDS, left to right) over the lower two thirds,
    a smooth ramp 0 -> 1 across the top third; g, b = 0, a = 1. Meant to be stored 8-bit."""
    u, v = _grid(w, h)
    band = np.asarray(ALPHA_BANDS)[np.minimum((u * len(ALPHA_BANDS)).astype(int),
                                              len(ALPHA_BANDS) - 1)]
    a = np.where(v > 2 / 3, u, band)
    z = np.zeros_like(a)
    return np.stack([a, z, z, np.ones_like(a)], -1).astype(np.float32)


@generator("transparency_simple_albedo")
def transparency_simple_albedo(w, h, rng):
    """rgb = a leafy albedo (green with a vein pattern and 5 % noise), a = 1."""
    u, v = _grid(w, h)
    veins = 0.5 + 0.5 * np.sin(30 * u + 10 * np.sin(6 * v))
    c = np.stack([0.25 + 0.2 * veins, 0.55 + 0.3 * veins, 0.2 + 0.1 * v], -1)
    c = c * (1 + 0.05 * rng.uniform(-1, 1, c.shape))
    return np.concatenate([c, np.ones(c.shape[:2] + (1,))], -1).astype(np.float32)
