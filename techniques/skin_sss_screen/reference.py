"""Screen-space subsurface scattering (slides 61-63), numpy float64, written from the formulas
of the cited sources, never from the template: the six-Gaussian profile of GPU Gems 3 ch. 14
(Table 14-1), G(v, r) = exp(-r^2 / 2v) / (2 pi v); the 9-tap quadrature the technique
declares (techniques/skin_sss_screen/technique.toml summary); exact = false: the 9-tap
weight table, one linear tap per offset of the skin-premultiplied light, the isotropic
(mip-level) footprint.
"""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference, rgba
from shadergen.reference.pixels import bilinear, pattern_index, pixel_grid
from shadergen.tables.jitter import alternating_table
# the profile's formula and the 9-tap table are declared data (shadergen/tables/skin.py)
from shadergen.tables.skin import (VARIANCES, WEIGHTS, annulus, profile, profile_mass,  # noqa: F401
                                   sss_weight_table)


def skin_bit(a: np.ndarray) -> np.ndarray:
    return np.round(np.asarray(a, np.float64) * 255.0).astype(int) % 2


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


def footprint(depth: np.ndarray, params: dict, height: int):
    """Metres of surface one pixel spans in x and y: the view footprint s at linear depth z
    (s = 2 z tan(fov / 2) / height) and the depth slope (the quad differences)."""
    z = depth[..., 0].astype(np.float64)
    s = z * 2.0 * np.tan(np.radians(params["fov_y"]) / 2) / height
    return np.hypot(s, quad_diff(z, 1)), np.hypot(s, quad_diff(z, 0))


def sss_radius(depth: np.ndarray, params: dict, height: int):
    """(kernel radius R in mm, pixels per mm in x and y) per pixel, from the depth buffer."""
    fx, fy = footprint(depth, params, height)
    ppm = params["world_per_mm"] / np.stack([fx, fy], -1)
    r = np.minimum(params["radius"], params["max_radius"] / np.max(ppm, -1))
    return r, ppm


def table_radius_px(depth: np.ndarray, params: dict, height: int) -> np.ndarray:
    """exact = false: the kernel radius in pixels from the isotropic footprint, the larger
    of the two axes' (the scale factor a texture's mip level comes from, GL 4.5 s8.14.1),
    squeezed to max_radius pixels."""
    fx, fy = footprint(depth, params, height)
    return np.minimum(params["radius"] * params["world_per_mm"] / np.maximum(fx, fy),
                      params["max_radius"])


def _table_form(inputs: dict, params: dict) -> np.ndarray:
    """out = sum_j W_kj s_j.rgb / sum_j W_kj s_j.a with s_0 = (light, 1) at the pixel and
    s_j the bilinear sample of the premultiplied light at uv + d_kj r_px / size: the
    bilinear weights times the skin bits, so the masked mean of the exact form."""
    light = inputs["light"].astype(np.float64)
    masked = inputs["masked"]
    h, w = light.shape[:2]
    x, y = pixel_grid(h, w)
    rpx = table_radius_px(inputs["depth"], params, h)
    taps, wt = sss_weight_table(params["patterns"], params["poisson"])
    k = pattern_index(x, y, params["patterns"])
    acc = wt[k, 0] * light[..., :3]
    wsum = wt[k, 0]
    for j in range(8):
        d = taps[k, j]
        s = bilinear(masked, (x + 0.5) / w + d[..., 0] * rpx / w,
                     (y + 0.5) / h + d[..., 1] * rpx / h)
        acc = acc + wt[k, j + 1] * s[..., :3]
        wsum = wsum + wt[k, j + 1] * s[..., 3:4]
    return acc / wsum


@reference("skin_sss_screen")
def skin_sss_screen(inputs: dict, params: dict) -> dict:
    light = inputs["light"].astype(np.float64)
    skin = skin_bit(light[..., 3:4]) == 1
    if not params["exact"]:
        return {"scattered": rgba(np.where(skin, _table_form(inputs, params), light[..., :3]))}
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
    out = np.where(skin, acc / wsum, light[..., :3])
    return {"scattered": rgba(out)}
