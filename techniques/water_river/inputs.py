"""water_river's input (catalogue section 7, seed slide 106): water_river_flow, what a river
path's polygons carry, seen through the camera of the water scene
(shadergen/inputs/water_scene.py): a river bending across the water plane towards the
camera."""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator
from shadergen.inputs.water_scene import water_surface

HALF_WIDTH = 2.5      # m
TOP_SPEED = 2.4       # m/s mid-stream


def centreline(z):
    """x of the path's centre line at z, and its first and second derivatives."""
    return (-2.5 + 1.6 * np.sin(0.22 * z), 1.6 * 0.22 * np.cos(0.22 * z),
            -1.6 * 0.22 ** 2 * np.sin(0.22 * z))


@generator("water_river_flow")
def water_river_flow(w, h, rng):
    """rg = flow velocity (x, z) in m/s along the centre line's tangent towards +z, fastest
    mid-stream (parabolic across, 0.15 of it at the banks), b = foam amount (0.25, rising to
    1 over the rapids at z in [-9, -5]), a = the centre line's signed curvature (1/m).
    Water outside the river carries a slow, straight drift."""
    s = water_surface(w, h, rng).astype(np.float64)
    x, z, water = s[..., 0], s[..., 2], s[..., 3] > 0
    xc, d1, d2 = centreline(z)
    t = np.stack([d1, np.ones_like(z)], -1) / np.sqrt(1.0 + d1 ** 2)[..., None]
    across = (x - xc) / np.sqrt(1.0 + d1 ** 2) / HALF_WIDTH
    speed = TOP_SPEED * np.clip(1.0 - across ** 2, 0.15, 1.0)
    rapids = np.clip(1.0 - np.abs(z + 7.0) / 2.0, 0.0, 1.0)
    amount = 0.25 + 0.75 * rapids
    curv = d2 / (1.0 + d1 ** 2) ** 1.5
    out = np.concatenate([t * speed[..., None], amount[..., None], curv[..., None]], -1)
    return np.where(water[..., None], out, 0.0).astype(np.float32)
