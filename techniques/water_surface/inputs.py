"""water_surface's input (catalogue section 7, seed slides 92-93): water_foam, the foam
texture seen through the camera of the water scene (shadergen/inputs/water_scene.py)."""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator, rgba
from shadergen.inputs.water_scene import water_surface


@generator("water_foam")
def water_foam(w, h, rng):
    """r = foam texture in [0, 1] on the water plane (blobs and streaks, seen through the
    camera), g = b = 0, a = 1."""
    s = water_surface(w, h, rng).astype(np.float64)
    x, z = s[..., 0], s[..., 2]
    blobs = np.sin(5.0 * x + 1.7 * np.sin(3.0 * z)) * np.sin(4.0 * z + 1.3 * np.sin(2.0 * x))
    f = np.clip(0.5 + 0.6 * blobs + 0.15 * rng.uniform(-1, 1, x.shape), 0.0, 1.0)
    return rgba(np.stack([f, np.zeros_like(f), np.zeros_like(f)], -1))
