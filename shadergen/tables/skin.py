"""Skin's declared tables: d'Eon's sum-of-Gaussians diffusion profile (skin_sss_screen) and
the texture-space blur's Gaussian bins (skin_sss_texture_blur), read by templates,
references and tests alike.
"""
from __future__ import annotations

import math

import numpy as np

from ..target import format_float
from . import table

# GPU Gems 3 ch. 14 (d'Eon & Luebke), Table 14-1: the six-Gaussian fit of the three-layer skin
# profile, variance in mm^2 and the RGB weight of each Gaussian; each column sums to 1.
SKIN_PROFILE = (
    (0.0064, (0.233, 0.455, 0.649)),
    (0.0484, (0.100, 0.336, 0.344)),
    (0.187, (0.118, 0.198, 0.0)),
    (0.567, (0.113, 0.007, 0.007)),
    (1.99, (0.358, 0.004, 0.0)),
    (7.41, (0.078, 0.0, 0.0)),
)


@table("skin_profile_variances")
def skin_profile_variances() -> list[str]:
    return [format_float(v) for v, _ in SKIN_PROFILE]


@table("skin_profile_weights")
def skin_profile_weights() -> list[str]:
    return [f"vec3({', '.join(format_float(c) for c in w)})" for _, w in SKIN_PROFILE]


def gauss_bins(taps: int = 7) -> list[float]:
    """GPU Gems 3 listing 14-5's blur curve {0.006, 0.061, 0.242, 0.383, ...}: the N(0, 1)
    mass of each unit-wide bin around the integer offsets, here exact (erf) and renormalised
    over the taps so the blur keeps energy (the listing's rounded values sum to 1.001)."""
    half = taps // 2
    cdf = [0.5 * (1 + math.erf((k + 0.5) / math.sqrt(2))) for k in range(-half - 1, half + 1)]
    mass = [b - a for a, b in zip(cdf[:-1], cdf[1:])]
    total = sum(mass)
    return [m / total for m in mass]


@table("skin_gauss_bins")
def skin_gauss_bins() -> list[str]:
    return [format_float(float(np.float32(w))) for w in gauss_bins()]


