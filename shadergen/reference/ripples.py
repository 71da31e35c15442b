"""Ripple octaves (numpy float64), written from the formula, never from the templates: the
swamp's own surface (seed slide 102) and the river's moving surface texture (slide 106).

h = sum_k A_k sin(theta_k), A_k = height a_k, L_k = len r_k, w_k = 2 pi / L_k,
theta_k = w_k D_k.(x, z) + w_k speed t, with (a_k, r_k, D_k) the octaves of
shadergen/tables/water.py. Evaluated at the float32 values the shader receives (its
temporal phase is exact in double-float to ~1 ULP of a period, as water_gerstner's).
"""
from __future__ import annotations

import numpy as np

from ..tables.water import swamp_ripple_octaves


def ripples(xz: np.ndarray, t, height, length, speed) -> tuple[np.ndarray, np.ndarray]:
    """(slope (..., 2) = (dh/dx, dh/dz), h (...)) at points xz (..., 2); t may be an array."""
    height, length, speed = (float(np.float32(v)) for v in (height, length, speed))
    t = np.asarray(t, np.float32).astype(np.float64)
    slope, h = np.zeros(xz.shape), np.zeros(xz.shape[:-1])
    for amp, rel, dx, dz in swamp_ripple_octaves():
        lk = float(np.float32(length * rel))        # the shader's float32 product
        w = 2.0 * np.pi / lk
        theta = w * (xz[..., 0] * dx + xz[..., 1] * dz) + 2.0 * np.pi * (speed * t / lk)
        slope += (height * amp * w * np.cos(theta))[..., None] * np.array([dx, dz])
        h += height * amp * np.sin(theta)
    return slope, h
