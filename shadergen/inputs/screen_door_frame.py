"""The frame an edge-AA pass sees after a screen-door surface was drawn (Drobot slides 19-20):
read by edge_aa (with its flag hint) and edge_aa_depth (its depth written with the hint).

The 2x2 ordered-dither thresholds of slide 17 are declared once, in shadergen/tables/dither.py.
"""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator
from shadergen.tables.dither import screen_door_kept


def _grid(w, h):
    return np.meshgrid((np.arange(w) + 0.5) / w, (np.arange(h) + 0.5) / h)


# The frame before edge AA: a wall at depth 4 m (normal +z, striped), an opaque sphere at the
# left (real depth/normal edges) and, at the right, a screen-door leaf 3 cm in front of the
# wall (below any depth threshold, normals within 11 degrees) in four alpha bands.
WALL_DEPTH, LEAF_DEPTH = 4.0, 3.97
LEAF_NORMAL = np.array([0.0, 0.2, 1.0]) / np.linalg.norm([0.0, 0.2, 1.0])
LEAF_ALPHAS = (0.2, 0.4, 0.6, 0.9)                 # 25, 50, 75, 100 %
SPHERE = (np.array([-0.45, 0.1]), 0.42, 3.0)       # screen centre, radius, depth of centre


def _frame(w, h):
    """Per pixel: colour (H, W, 3), unit normal (H, W, 3), linear depth, screen-door flag."""
    u, v = _grid(w, h)
    x, y = u * 2 - 1, (v * 2 - 1) * (h / w)
    color = np.stack([0.6 + 0.3 * (np.floor(y * 6) % 2), 0.5 + 0.0 * x, 0.45 + 0.1 * x], -1)
    normal = np.broadcast_to(np.array([0.0, 0.0, 1.0]), color.shape).copy()
    depth = np.full(x.shape, WALL_DEPTH)
    (cx, cy), r, cz = SPHERE
    rho2 = (x - cx) ** 2 + (y - cy) ** 2
    ins = rho2 < r * r
    nz = np.sqrt(np.clip(r * r - rho2, 0, None))
    n_s = np.stack([(x - cx) / r, (y - cy) / r, nz / r], -1)
    light = np.array([0.4, 0.5, 0.77]) / np.linalg.norm([0.4, 0.5, 0.77])
    shade = np.clip(n_s @ light, 0, None)[..., None] * [1.6, 0.5, 0.4] + 0.05
    color = np.where(ins[..., None], shade, color)
    normal = np.where(ins[..., None], n_s, normal)
    depth = np.where(ins, cz - nz, depth)
    leaf = (x > 0.1) & (x < 0.9) & (np.abs(y) < 0.8 * (h / w))
    band = np.minimum(((y / (h / w) + 0.8) / 1.6 * 4).astype(int), 3).clip(0)
    alpha = np.asarray(LEAF_ALPHAS)[band]
    px, py = np.meshgrid(np.arange(w), np.arange(h))
    flag = leaf & screen_door_kept(px, py, alpha)
    leaf_color = np.stack([0.2 + 0.1 * np.sin(20 * x), 0.7 + 0.0 * x, 0.25 + 0.0 * x], -1)
    color = np.where(flag[..., None], leaf_color, color)
    normal = np.where(flag[..., None], LEAF_NORMAL, normal)
    depth = np.where(flag, LEAF_DEPTH, depth)
    return color, normal, depth, flag


@generator("transparency_simple_frame")
def transparency_simple_frame(w, h, rng):
    """rgb = the lit frame with the dithered leaf in it (HDR up to ~1.6), a = 1."""
    c, _, _, _ = _frame(w, h)
    return np.concatenate([c, np.ones(c.shape[:2] + (1,))], -1).astype(np.float32)


@generator("transparency_simple_normal_depth")
def transparency_simple_normal_depth(w, h, rng):
    """rgb = unit view-space normal, a = linear view depth (m)."""
    _, n, z, _ = _frame(w, h)
    return np.concatenate([n, z[..., None]], -1).astype(np.float32)


@generator("transparency_simple_flags")
def transparency_simple_flags(w, h, rng):
    """r = 1 where a screen-door (dithered) surface wrote the pixel -- the a = 1 that
    screen_door writes to its G-buffer -- else 0; g, b = 0, a = 1. Meant to be 8-bit."""
    _, _, _, f = _frame(w, h)
    z = np.zeros(f.shape)
    return np.stack([f.astype(float), z, z, np.ones(f.shape)], -1).astype(np.float32)
