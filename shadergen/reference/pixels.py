"""Per-pixel helpers the references of several techniques share: the pixel grid, the ALU
pixel hash (R2 lattice), the alternating-pattern index, a bilinear sample at (u, v).
"""
from __future__ import annotations

import numpy as np

from .texture import sample_linear

# R2 lattice constants (Roberts 2018, 0.7548776662 and 0.5698402910) rounded to 12 bits.
HASH_A = (3092 / 4096, 2334 / 4096)


def pixel_grid(h: int, w: int) -> tuple[np.ndarray, np.ndarray]:
    """Integer pixel coordinates (x, y), row 0 = pixel y 0."""
    return np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))


def pixel_hash(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """fract(x a1 + y a2) in [0, 1)."""
    v = x * HASH_A[0] + y * HASH_A[1]
    return v - np.floor(v)


def bilinear(tex: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Bilinear sample of (H, W, C) `tex` at normalized (u, v) (texture.sample_linear)."""
    return sample_linear(tex, np.stack([u, v], -1))


def pattern_index(x: np.ndarray, y: np.ndarray, k: int) -> np.ndarray:
    """The alternating pattern of pixel (x, y): (x + y s) mod K, s = 1 for K <= 3 (K = 2:
    slide 11's (x + y) % 2), else K / 2 (K = 4: all four in every 2x2 block)."""
    s = 1 if k <= 3 else k // 2
    return ((x + y * s) % k).astype(int)
