"""jitter_disk_blur's inputs (Drobot slide 7): the per-pixel rotation texture of the rotating
disk (its light buffer, shared with jitter_alt_blur: shadergen/inputs/jitter_light.py).
"""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator


@generator("jitter_rotation")
def jitter_rotation(w, h, rng):
    """Per-pixel random rotation for the rotating disk (slide 7, "get random normal vector"):
    rg = 0.5 + 0.5 (cos t, sin t) with t uniform in [0, 2 pi); b = 0, a = 1. Meant to be
    stored 8-bit: the shader renormalizes 2 rg - 1."""
    t = rng.uniform(0, 2 * np.pi, (h, w))
    return np.stack([0.5 + 0.5 * np.cos(t), 0.5 + 0.5 * np.sin(t), np.zeros_like(t),
                     np.ones_like(t)], -1).astype(np.float32)
