"""The oily layer's procedural surfaces (a unit sphere over a background plane) and its skin
specular map."""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator, rgba


def _grid(w: int, h: int):
    """Pixel-centre coordinates in [-1.2, 1.2] (x) with square pixels."""
    x = (np.arange(w) + 0.5) / w * 2.4 - 1.2
    y = ((np.arange(h) + 0.5) / h * 2.4 - 1.2) * (h / w)
    return np.meshgrid(x, y)


def _sphere(w: int, h: int):
    """Unit sphere at the origin seen along -z, over a background plane z = -1."""
    x, y = _grid(w, h)
    r2 = x * x + y * y
    inside = r2 < 1.0
    z = np.where(inside, np.sqrt(np.clip(1.0 - r2, 0.0, None)), -1.0)
    n = np.where(inside[..., None], np.stack([x, y, z], -1), np.array([0.0, 0.0, 1.0]))
    p = np.stack([x, y, z], -1)
    return n, p, inside


@generator("sphere_normal")
def sphere_normal(w, h, rng):
    n, _, _ = _sphere(w, h)
    return rgba(n / np.linalg.norm(n, axis=-1, keepdims=True))


@generator("sphere_position")
def sphere_position(w, h, rng):
    _, p, _ = _sphere(w, h)
    return rgba(p)


@generator("skin_specular_map")
def skin_specular_map(w, h, rng):
    """r = rho_s in [0.1, 0.9], g = gloss in [0, 1]: smooth bands plus per-pixel noise."""
    x, y = _grid(w, h)
    rho = 0.5 + 0.3 * np.sin(3.0 * x) * np.cos(2.0 * y) + 0.1 * rng.uniform(-1, 1, x.shape)
    gloss = 0.5 + 0.4 * np.cos(4.0 * x + y) + 0.1 * rng.uniform(-1, 1, x.shape)
    return rgba(np.stack([rho, gloss, np.zeros_like(x)], -1))
