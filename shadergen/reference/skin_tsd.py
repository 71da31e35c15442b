"""Texture-space diffusion's separable step (slide 58; GPU Gems 3 ch. 14.4), numpy float64
from the formulas, shared by skin_sss_texture_blur and skin_tsd_blur: 7 bilinear taps
(k - 3) sigma_uv apart along u or v, weighted by the unit-bin masses of N(0, 1) (listing
14-5's curve, renormalised)."""
from __future__ import annotations

import numpy as np

from ..tables.skin import gauss_bins
from .pixels import bilinear


def blur7(tex: np.ndarray, u: np.ndarray, v: np.ndarray, step: np.ndarray,
          vertical) -> np.ndarray:
    """sum_k c_k tex(uv + (k - 3) step e_axis), rgb; `vertical` a bool or a per-pixel mask."""
    out = 0.0
    vertical = np.asarray(vertical, bool)
    for k, c in enumerate(gauss_bins()):
        off = (k - 3) * step
        out = out + c * bilinear(tex, u + np.where(vertical, 0.0, off),
                                 v + np.where(vertical, off, 0.0))[..., :3]
    return out
