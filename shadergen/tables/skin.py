"""Skin's declared tables: d'Eon's sum-of-Gaussians diffusion profile (skin_sss_screen) and
the texture-space blur's Gaussian bins (skin_sss_texture_blur), read by templates,
references and tests alike.
"""
from __future__ import annotations

import functools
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


# -- screen-space SSS: the profile and the 9-tap weight table (skin_sss_screen) ---------------

VARIANCES = np.array([v for v, _ in SKIN_PROFILE])             # mm^2
WEIGHTS = np.array([w for _, w in SKIN_PROFILE])                # (6, 3)
# The kernel the 9-tap weight table is computed for (skin_sss_screen's radius default: 3 sigma
# of the widest Gaussian, 7.41 mm^2). With exact = false the run-time radius only scales the
# tap distance (slide 62: "weight table and distance tweaked"), the weights stay these.
TABLE_RADIUS_MM = 8.0


def profile(r) -> np.ndarray:
    """R(r) = sum_i w_i exp(-r^2 / 2 v_i) / (2 pi v_i), per channel: (..., 3), r in mm."""
    r = np.asarray(r, np.float64)[..., None]
    return (np.exp(-r * r / (2 * VARIANCES)) / (2 * np.pi * VARIANCES)) @ WEIGHTS


def profile_mass(a) -> np.ndarray:
    """Integral of R over the disc of radius a: sum_i w_i (1 - exp(-a^2 / 2 v_i))."""
    a = np.asarray(a, np.float64)[..., None]
    return -np.expm1(-a * a / (2 * VARIANCES)) @ WEIGHTS


def annulus(d: np.ndarray) -> np.ndarray:
    """Unit-disc offsets -> the annulus [1/3, 1], preserving area: |d'|^2 = 1/9 + 8/9 |d|^2."""
    r2 = np.sum(d * d, -1, keepdims=True)
    return d * np.sqrt((1.0 + 8.0 * r2) / (9.0 * r2))


def _table_args(patterns, poisson) -> tuple[int, bool]:
    """Template spelling ("2", "true") or Python values -> (int, bool)."""
    return int(patterns), poisson if isinstance(poisson, bool) else str(poisson) == "true"


@functools.cache
def sss_weight_table(patterns, poisson) -> tuple[np.ndarray, np.ndarray]:
    """The 9-tap table of slides 61-62 for a kernel of TABLE_RADIUS_MM: (K, 8, 2) tap offsets
    in the unit annulus [1/3, 1] (the alternating patterns of _lib/jitter.j2, mapped
    area-preservingly) and (K, 9, 3) weights, centre first: the centre cell's profile mass
    inside R/3, each ring tap R(r_j) pi R^2 / 9 (9 equal-area cells), normalised to sum 1
    per channel and pattern. Both float32-exact: what the shader folds in."""
    from .jitter import alternating_table
    k, poisson = _table_args(patterns, poisson)
    taps = annulus(alternating_table(k, 8, "poisson" if poisson else "uniform"))
    taps = taps.astype(np.float32).astype(np.float64)
    rr = TABLE_RADIUS_MM
    ring = np.pi * rr * rr / 9 * profile(np.hypot(taps[..., 0], taps[..., 1]) * rr)  # (K, 8, 3)
    centre = np.broadcast_to(profile_mass(rr / 3), (k, 1, 3))
    w = np.concatenate([centre, ring], 1)
    w = w / w.sum(1, keepdims=True)
    return taps, w.astype(np.float32).astype(np.float64)


@table("skin_sss_table_offsets")
def skin_sss_table_offsets(patterns, poisson) -> list[str]:
    """index = pattern * 8 + tap."""
    taps, _ = sss_weight_table(*_table_args(patterns, poisson))
    return [f"vec2({format_float(x + 0.0)}, {format_float(y + 0.0)})"
            for x, y in taps.reshape(-1, 2)]


@table("skin_sss_table_weights")
def skin_sss_table_weights(patterns, poisson) -> list[str]:
    """index = pattern * 9 + tap (tap 0: the centre)."""
    _, w = sss_weight_table(*_table_args(patterns, poisson))
    return [f"vec3({', '.join(format_float(c + 0.0) for c in row)})" for row in w.reshape(-1, 3)]


@table("skin_sss_table_radius")
def skin_sss_table_radius() -> float:
    return TABLE_RADIUS_MM


# -- texture-space diffusion chain (skin_tsd_*) ---------------------------------------------

def tsd_increments() -> list[float]:
    """The variance each Gaussian step of the chain adds (GPU Gems 3 ch. 14.4: Gaussians
    convolve by adding variances): v_0, v_1 - v_0, ..., v_5 - v_4 (mm^2)."""
    v = [0.0] + [x for x, _ in SKIN_PROFILE]
    return [b - a for a, b in zip(v[:-1], v[1:])]


TSD_PASSES = 2 * len(SKIN_PROFILE)    # a u pass and a v pass per Gaussian


@table("skin_tsd_increments")
def skin_tsd_increments() -> list[str]:
    return [format_float(float(np.float32(x))) for x in tsd_increments()]
