"""Screen-space subsurface scattering (slides 61-63), numpy float64, written from the formulas
of the cited sources, never from the template: the six-Gaussian profile of GPU Gems 3 ch. 14
(Table 14-1), G(v, r) = exp(-r^2 / 2v) / (2 pi v); the 9-tap quadrature the technique
declares (techniques/skin_sss_screen/technique.toml summary).
"""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference, rgba
from shadergen.reference.pixels import pattern_index, pixel_grid
from shadergen.tables.jitter import alternating_table
from shadergen.tables.skin import SKIN_PROFILE


VARIANCES = np.array([v for v, _ in SKIN_PROFILE])            # mm^2
WEIGHTS = np.array([w for _, w in SKIN_PROFILE])               # (6, 3)


def profile(r: np.ndarray) -> np.ndarray:
    """R(r) = sum_i w_i exp(-r^2 / 2 v_i) / (2 pi v_i), per channel: (..., 3), r in mm."""
    r = np.asarray(r, np.float64)[..., None]
    g = np.exp(-r * r / (2 * VARIANCES)) / (2 * np.pi * VARIANCES)          # (..., 6)
    return g @ WEIGHTS


def profile_mass(a: np.ndarray) -> np.ndarray:
    """Integral of R over the disc of radius a: sum_i w_i (1 - exp(-a^2 / 2 v_i))."""
    a = np.asarray(a, np.float64)[..., None]
    return -np.expm1(-a * a / (2 * VARIANCES)) @ WEIGHTS


def skin_bit(a: np.ndarray) -> np.ndarray:
    return np.round(np.asarray(a, np.float64) * 255.0).astype(int) % 2


def annulus(d: np.ndarray) -> np.ndarray:
    """Unit-disc offsets -> the annulus [1/3, 1], preserving area: |d'|^2 = 1/9 + 8/9 |d|^2."""
    r2 = np.sum(d * d, -1, keepdims=True)
    return d * np.sqrt((1.0 + 8.0 * r2) / (9.0 * r2))


def sss_taps(patterns: int, poisson: bool) -> np.ndarray:
    """(K, 8, 2) tap offsets in the unit annulus [1/3, 1]."""
    return annulus(alternating_table(patterns, 8, "poisson" if poisson else "uniform"))


def masked_bilinear(light: np.ndarray, x: np.ndarray, y: np.ndarray):
    """Bilinear sample at texel position (x, y) (centres at +0.5, clamp to edge), each texel
    weighted by its skin bit: (sum w m rgb, sum w m)."""
    h, w = light.shape[:2]
    q, r = x - 0.5, y - 0.5
    x0, y0 = np.floor(q), np.floor(r)
    fx, fy = q - x0, r - y0
    rgb, kept = 0.0, 0.0
    for dx, wx in ((0, 1 - fx), (1, fx)):
        for dy, wy in ((0, 1 - fy), (1, fy)):
            xi = np.clip(x0 + dx, 0, w - 1).astype(int)
            yi = np.clip(y0 + dy, 0, h - 1).astype(int)
            t = light[yi, xi].astype(np.float64)
            wt = wx * wy * skin_bit(t[..., 3])
            rgb = rgb + wt[..., None] * t[..., :3]
            kept = kept + wt
    return rgb, kept


def quad_diff(a: np.ndarray, axis: int) -> np.ndarray:
    """The 2x2-quad difference along `axis` (1 = x, 0 = y): a[p | 1] - a[p & ~1], clamped."""
    n = a.shape[axis]
    idx = np.arange(n)
    hi = np.take(a, np.minimum(idx | 1, n - 1), axis=axis)
    lo = np.take(a, idx & ~1, axis=axis)
    return hi - lo


def sss_radius(depth: np.ndarray, params: dict, height: int):
    """(kernel radius R in mm, pixels per mm in x and y) per pixel, from the depth buffer."""
    z = depth[..., 0].astype(np.float64)
    s = z * 2.0 * np.tan(np.radians(params["fov_y"]) / 2) / height
    fx = np.hypot(s, quad_diff(depth[..., 0].astype(np.float64), 1))
    fy = np.hypot(s, quad_diff(depth[..., 0].astype(np.float64), 0))
    ppm = params["world_per_mm"] / np.stack([fx, fy], -1)
    r = np.minimum(params["radius"], params["max_radius"] / np.max(ppm, -1))
    return r, ppm


@reference("skin_sss_screen")
def skin_sss_screen(inputs: dict, params: dict) -> dict:
    light = inputs["light"].astype(np.float64)
    h, w = light.shape[:2]
    x, y = pixel_grid(h, w)
    r, ppm = sss_radius(inputs["depth"], params, h)
    taps = sss_taps(params["patterns"], params["poisson"])[pattern_index(x, y, params["patterns"])]
    acc = profile_mass(r / 3) * light[..., :3]                      # centre cell, this texel
    wsum = profile_mass(r / 3)
    cell = np.pi * r * r / 9
    for j in range(8):
        d = taps[..., j, :]
        wt = cell[..., None] * profile(np.hypot(d[..., 0], d[..., 1]) * r)
        rgb, kept = masked_bilinear(light, x + 0.5 + d[..., 0] * r * ppm[..., 0],
                                    y + 0.5 + d[..., 1] * r * ppm[..., 1])
        acc = acc + wt * rgb
        wsum = wsum + wt * kept[..., None]
    out = np.where(skin_bit(light[..., 3:4]) == 1, acc / wsum, light[..., :3])
    return {"scattered": rgba(out)}
