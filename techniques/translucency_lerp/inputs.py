"""Procedural inputs only translucency_lerp reads (seed slide 48):

- ``translucency_map``: r = per-pixel translucency of the surface (smooth bands over the
  glass sphere of shadergen/inputs/glass_scene.py), a = the sphere's coverage.

Its back buffer is the shared glass scene's, its pyramid levels are
shadergen/inputs/backbuffer_pyramid.py's.
"""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator, rgba
from shadergen.inputs.glass_scene import scene


@generator("translucency_map")
def translucency_map(w, h, rng):
    s = scene(w, h)
    x, y = s["position"][..., 0], s["position"][..., 1]
    amount = np.clip(0.5 + 0.6 * x + 0.15 * np.sin(5.0 * y), 0.0, 1.0)
    amount = np.where(s["coverage"] > 0, amount, 0.0)
    zero = np.zeros_like(amount)
    return rgba(np.stack([amount, zero, zero], -1), s["coverage"])
