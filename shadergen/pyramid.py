"""The back buffer's hierarchical downscale-and-blur pyramid (Drobot, seed slides 29, 48): one
level's formula, in one neutral place, because both sides need it -- the float64 reference of
pyramid_downsample (techniques/pyramid_downsample/reference.py) and the generators of the
pyramid_level1..3 inputs (shadergen/inputs/backbuffer_pyramid.py), which are what that stage
produces. Neither imports the other.

Written from the formula (numpy float64), never from the templates:
- one pyramid level halves each axis with the separable binomial kernel [1, 3, 3, 1] / 8 on
  the source grid (output texel i covers source texels 2i-1 .. 2i+2), clamp to edge; or, the
  cheap variant, the 2x2 box [1, 1] / 2. Both weigh every source texel 1/4 in total (also at
  the clamped borders), so a level keeps the mean brightness of its source exactly.
"""
from __future__ import annotations

import numpy as np

TENT = np.array([1.0, 3.0, 3.0, 1.0]) / 8.0
BOX = np.array([1.0, 1.0]) / 2.0


def _down_axis(a: np.ndarray, axis: int, kernel: np.ndarray) -> np.ndarray:
    n = a.shape[axis]
    if n % 2:
        raise ValueError(f"a pyramid level halves its source; size {n} is odd")
    half = (len(kernel) - 2) // 2                     # source taps before the 2x2 block
    idx = np.arange(n // 2)[:, None] * 2 - half + np.arange(len(kernel))[None, :]
    taps = np.take(a, np.clip(idx, 0, n - 1), axis=axis)      # (..., n/2, k, ...)
    shape = [1] * taps.ndim
    shape[axis + 1] = len(kernel)
    return np.sum(taps * kernel.reshape(shape), axis=axis + 1)


def downsample(img: np.ndarray, tent: bool = True) -> np.ndarray:
    """One pyramid level: (2h, 2w, C) -> (h, w, C), float64."""
    k = TENT if tent else BOX
    a = np.asarray(img, np.float64)
    return _down_axis(_down_axis(a, 0, k), 1, k)
