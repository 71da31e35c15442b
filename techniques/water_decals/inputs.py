"""water_decals' inputs (catalogue section 7, seed slide 96): water_decal, a decal texture of
floating leaves (rgb = albedo, a = coverage), and water_color, the water pass's colour as the
decal pass receives it (a blue-green sea over the water scene's surface, land the back
buffer), seen through the camera of the water scene (shadergen/inputs/water_scene.py)."""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator, rgba
from shadergen.inputs.water_scene import _centres, water_backbuffer, water_surface


@generator("water_decal")
def water_decal(w, h, rng):
    """Round leaves of radius 0.06 .. 0.14 (uv) on a 4 x 4 jittered grid, each with a notch,
    a darker rim and its own green; coverage 1 inside, a one-texel-wide soft edge, 0 at the
    texture's border."""
    u, v = _centres(w, h)
    albedo, cover = np.zeros((h, w, 3)), np.zeros((h, w))
    for i in range(4):
        for j in range(4):
            cu, cv = (i + 0.5 + rng.uniform(-0.25, 0.25)) / 4, (j + 0.5 + rng.uniform(-0.25, 0.25)) / 4
            r = rng.uniform(0.06, 0.14)
            dist = np.hypot(u - cu, v - cv) / r
            notch = (np.abs(np.arctan2(v - cv, u - cu) - rng.uniform(-3, 3)) < 0.25) & (dist < 1)
            inside = np.clip((1.0 - dist) * r * max(w, h), 0.0, 1.0) * ~notch
            green = np.array([0.18, 0.42, 0.1]) * rng.uniform(0.7, 1.2)
            shade = green * (0.75 + 0.25 * np.clip(1.2 - dist, 0, 1))[..., None]
            albedo = np.where((inside > cover)[..., None], shade, albedo)
            cover = np.maximum(cover, inside)
    # nothing within two texels of the border: where float32 and float64 disagree on whether
    # a pixel is inside the decal's extent, both see no decal
    border = ((u > 2.0 / w) & (u < 1.0 - 2.0 / w) & (v > 2.0 / h) & (v < 1.0 - 2.0 / h))
    return rgba(albedo, cover * border)


@generator("water_color")
def water_color(w, h, rng):
    """The shaded water a decal pass blends onto: deep blue-green to shallow turquoise with
    depth along the view, a little noise; land keeps the back buffer."""
    s = water_surface(w, h, rng).astype(np.float64)
    bb = water_backbuffer(w, h, rng).astype(np.float64)
    far = np.clip(-s[..., 2] / 20.0, 0.0, 1.0)[..., None]
    sea = np.array([0.05, 0.3, 0.33]) * (1 - far) + np.array([0.02, 0.12, 0.18]) * far
    sea = sea * (1.0 + 0.05 * rng.uniform(-1, 1, s.shape[:2]))[..., None]
    return rgba(np.where((s[..., 3] > 0)[..., None], sea, bb[..., :3]))
