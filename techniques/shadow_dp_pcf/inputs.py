"""shadow_dp_pcf's inputs (Drobot slides 10-11): receivers lit by a point light and the
dual-paraboloid shadow map that light would render.

Scene (world space, metres): a point light at LIGHT_POS = (0, 0, 0); receivers are the floor
z = -1 (left half of the picture, below the light: the front hemisphere) and the ceiling
z = +1 (right half, above it: the back hemisphere), each over x, y in [-1.1, 1.1], so no
receiver is within 57 degrees of the paraboloids' seam (|s| <= 0.55); spheres hang between
the light and each plane and cast the shadows.

Dual-paraboloid convention (Brabec, Annen, Seidel 2002), shared with the generic
`paraboloid_shadow_map` of shadergen/inputs/gbuffer.py: a unit direction v from the light
maps to s = v.xy / (1 + |v.z|) and texel uv = 0.5 s + 0.5; r holds the front map (v.z <= 0,
towards -z), g the back map (v.z > 0), each distance / FAR, and 1 outside the unit disc or
where the ray leaves the scene.
"""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator

LIGHT_POS = np.array([0.0, 0.0, 0.0])
FAR = 4.0
PLANE_Z = 1.0
EXTENT = 1.1
SPHERES = [(np.array([0.35, 0.2, -0.55]), 0.15), (np.array([-0.3, -0.35, -0.45]), 0.12),
           (np.array([0.0, 0.3, 0.5]), 0.18), (np.array([-0.45, -0.25, 0.62]), 0.1),
           (np.array([0.5, -0.45, 0.7]), 0.07)]


def receivers(w: int, h: int) -> np.ndarray:
    """(H, W, 3) world positions: floor panel on the left, ceiling panel on the right."""
    half = max(1, w // 2)
    px = np.arange(w)
    right = px >= half
    local = np.where(right, (px - half + 0.5) / max(1, w - half), (px + 0.5) / half)
    x = (local * 2 - 1) * EXTENT
    y = ((np.arange(h) + 0.5) / h * 2 - 1) * EXTENT
    xx, yy = np.meshgrid(x, y)
    zz = np.broadcast_to(np.where(right, PLANE_Z, -PLANE_Z), xx.shape)
    return np.stack([xx, yy, zz], -1)


def trace(origin: np.ndarray, dirs: np.ndarray) -> np.ndarray:
    """Distance along unit `dirs` to the nearest sphere or plane z = +-1 (inf: none)."""
    dz = dirs[..., 2]
    with np.errstate(divide="ignore"):
        t = np.where(dz < 0, (-PLANE_Z - origin[2]) / dz,
                     np.where(dz > 0, (PLANE_Z - origin[2]) / dz, np.inf))
    for c, r in SPHERES:
        oc = origin - c
        b = np.sum(dirs * oc, -1)
        disc = b * b - (np.sum(oc * oc) - r * r)
        ts = -b - np.sqrt(np.maximum(disc, 0.0))
        t = np.where((disc > 0) & (ts > 0) & (ts < t), ts, t)
    return t


def paraboloid_directions(w: int, h: int, sign: float):
    """Unit directions of the texel centres of one paraboloid map (sign -1: front, +1: back)
    and the inside-the-disc mask."""
    u = (np.arange(w) + 0.5) / w * 2 - 1
    v = (np.arange(h) + 0.5) / h * 2 - 1
    sx, sy = np.meshgrid(u, v)
    r2 = sx * sx + sy * sy
    d = np.stack([2 * sx, 2 * sy, sign * (1 - r2)], -1) / (1 + r2)[..., None]
    return d, r2 <= 1


@generator("shadow_dp_position")
def shadow_dp_position(w, h, rng):
    """rgb = receiver world position (floor | ceiling panels), a = 1."""
    p = receivers(w, h)
    return np.concatenate([p, np.ones(p.shape[:2] + (1,))], -1).astype(np.float32)


@generator("shadow_dp_map")
def shadow_dp_map(w, h, rng):
    """r = front paraboloid (towards -z) distance / FAR, g = back (+z), b = 0, a = 1."""
    out = []
    for sign in (-1.0, 1.0):
        d, inside = paraboloid_directions(w, h, sign)
        t = trace(LIGHT_POS, d)
        out.append(np.where(inside & np.isfinite(t), np.minimum(t / FAR, 1.0), 1.0))
    return np.stack([out[0], out[1], np.zeros_like(out[0]), np.ones_like(out[0])],
                    -1).astype(np.float32)
