"""water_normal_blend's inputs (seed slide 84): two tileable tangent-space normal maps standing
in for the artist-made textures the talk blends (none ship with shadergen): each the normal
of a sum of sines whose frequencies are whole numbers of cycles per tile, so the map repeats
exactly; RGB8 codes c = 0.5 + 0.5 n (declare the input unorm8: every backend and the
reference read the same codes)."""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator, rgba
from shadergen.inputs.water_scene import _centres

# (amplitude, cycles per tile along u, along v): broad swell-like ripples, then fine ones
RIPPLES = {"water_detail_a": [(0.030, 1, 2), (0.020, 3, -1), (0.010, -2, 5), (0.006, 7, 4)],
           "water_detail_b": [(0.025, 2, -3), (0.015, -4, 1), (0.009, 5, 6), (0.005, -9, 3)]}


def _detail(kind: str):
    def gen(w, h, rng):
        u, v = _centres(w, h)                 # texel centres in [0, 1): one tile
        dhu, dhv = np.zeros_like(u), np.zeros_like(u)
        for a, m, n in RIPPLES[kind]:
            ph = rng.uniform(0.0, 2.0 * np.pi)
            c = 2.0 * np.pi * a * np.cos(2.0 * np.pi * (m * u + n * v) + ph)
            dhu, dhv = dhu + m * c, dhv + n * c
        nrm = np.stack([-dhu, -dhv, np.ones_like(u)], -1)
        nrm /= np.linalg.norm(nrm, axis=-1, keepdims=True)
        return rgba(0.5 + 0.5 * nrm)
    gen.__qualname__ = kind
    return gen


for _kind in RIPPLES:
    generator(_kind)(_detail(_kind))
