"""semi_bilateral_upscale's float64 reference (slide 41 + Kircher & Lawrance, "Inferred
Lighting", Sandbox 2009): discontinuity-sensitive upsampling, i.e. bilinear weights of the
low-res taps biased by depth / object id / normal comparisons with the full-resolution
G-buffer, renormalised."""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference, rgba
from shadergen.reference.semi_layers import f64


def bilinear_upscale(lo: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """Plain bilinear 2x upscale (texel centres at +0.5, clamp to edge): the baseline the
    bilateral filter is compared with in benchmarks/bench_reconstruction.py."""
    return _dsf(lo, size, None)


def _dsf(lo: np.ndarray, size: tuple[int, int], geometry) -> np.ndarray:
    """Upsample lo (h/2, w/2, c) to size = (w, h). geometry = None: plain bilinear; else
    (weight_fn) giving each tap's non-negative bias from its low-res texel indices."""
    w, h = size
    lo = f64(lo)[: h // 2, : w // 2]
    lh, lw = lo.shape[:2]
    # Full-res pixel centre x + 0.5 in low-res texel units, minus the texel-centre offset.
    u = (np.arange(w) + 0.5) / 2.0 - 0.5
    v = (np.arange(h) + 0.5) / 2.0 - 0.5
    x0, y0 = np.floor(u).astype(int), np.floor(v).astype(int)
    fu, fv = u - x0, v - y0
    taps = []
    for oy in (0, 1):
        for ox in (0, 1):
            tx = np.clip(x0 + ox, 0, lw - 1)
            ty = np.clip(y0 + oy, 0, lh - 1)
            bw = (fu if ox else 1.0 - fu)[None, :] * (fv if oy else 1.0 - fv)[:, None]
            taps.append((tx, ty, bw))
    if geometry is None:
        weights = [bw for _, _, bw in taps]
    else:
        weights = geometry(taps)
    num = sum(wt[..., None] * lo[ty[:, None], tx[None, :]] for (tx, ty, _), wt in zip(taps, weights))
    return num / sum(weights)[..., None]


@reference("semi_bilateral_upscale")
def semi_bilateral_upscale(inputs: dict, params: dict) -> dict:
    geom, oid = f64(inputs["geom"]), f64(inputs["obj_id"])[..., 0]
    geom_lo, oid_lo = f64(inputs["geom_lo"]), f64(inputs["obj_id_lo"])[..., 0]
    h, w = geom.shape[:2]
    z, nrm = geom[..., 3], geom[..., :3]
    tol, cmin, floor_w = params["depth_tolerance"], params["normal_cos"], params["weight_floor"]

    def geometry(taps):
        same, bias = [], []
        for tx, ty, _ in taps:
            gl = geom_lo[ty[:, None], tx[None, :]]
            same.append(oid_lo[ty[:, None], tx[None, :]] == oid)
            depth_ok = np.clip(1.0 - np.abs(gl[..., 3] - z) / (tol * z), 0.0, 1.0)
            normal_ok = np.clip((np.sum(gl[..., :3] * nrm, -1) - cmin) / (1.0 - cmin), 0.0, 1.0)
            bias.append(floor_w + (1.0 - floor_w) * depth_ok * normal_ok)
        any_same = np.any(same, axis=0)
        # Taps of another object get no weight; with no tap of the pixel's object at all,
        # fall back to plain bilinear.
        return [bw * np.where(any_same, s * g, 1.0)
                for (_, _, bw), s, g in zip(taps, same, bias)]

    color = _dsf(inputs["color_lo"][..., :3], (w, h), geometry)
    return {"color": rgba(color)}
