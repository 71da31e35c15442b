"""Jittering's shared input (Drobot slides 6-13): the procedural light buffer both jittered
gathers (jitter_disk_blur, jitter_alt_blur) blur; their sample tables are
shadergen/tables/jitter.py, the rotating disk's rotation texture is
techniques/jitter_disk_blur/inputs.py.
"""
from __future__ import annotations

import numpy as np

from . import generator


def _grid(w, h):
    x = (np.arange(w) + 0.5) / w * 2 - 1
    y = ((np.arange(h) + 0.5) / h * 2 - 1) * (h / w)
    return np.meshgrid(x, y)


@generator("jitter_light")
def jitter_light(w, h, rng):
    """A light accumulation buffer with what a blur must cope with: a lit sphere (r = 0.7)
    with an HDR highlight (up to ~2.3) over a floor with a fine checker of lit stripes
    (hard edges every 1/16 of the width) and 2 % per-pixel noise; a = 1."""
    x, y = _grid(w, h)
    r2 = x * x + y * y
    inside = r2 < 0.49
    nz = np.sqrt(np.clip(0.49 - r2, 0, None)) / 0.7
    n = np.stack([x / 0.7, y / 0.7, nz], -1)
    l = np.array([0.5, 0.6, 0.62]) / np.linalg.norm([0.5, 0.6, 0.62])
    ndl = np.clip(n @ l, 0, None)
    spec = np.clip(n @ (l + [0, 0, 1]) / np.linalg.norm(l + [0, 0, 1]), 0, None) ** 40
    sphere = ndl[..., None] * [1.0, 0.8, 0.6] + 1.5 * spec[..., None]
    checker = ((np.floor((x + 1) * 8) + np.floor((y + 1) * 8)) % 2)
    floor = (0.15 + 0.6 * checker)[..., None] * [0.5, 0.7, 1.0]
    c = np.where(inside[..., None], sphere, floor)
    c = c * (1 + 0.02 * rng.uniform(-1, 1, c.shape))
    return np.concatenate([c, np.ones(c.shape[:2] + (1,))], -1).astype(np.float32)

