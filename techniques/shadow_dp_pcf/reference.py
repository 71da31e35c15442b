"""shadow_dp_pcf's reference (Drobot slides 10-11): dual-paraboloid lookup with jittered PCF.

Paraboloid mapping after Brabec, Annen, Seidel, "Shadow mapping for hemispherical and
omnidirectional light sources" (2002): s = v.xy / (1 + |v.z|); the map layout is the one
techniques/shadow_dp_pcf/inputs.py documents (r front = towards -z, g back). Slide 11's patterns
(gPCFJitter1/2) are the k = 2 square ring of the declared table (tables/jitter.py).
"""
from __future__ import annotations

import numpy as np

from shadergen.reference import normalize, reference
from shadergen.reference.pixels import pattern_index, pixel_grid, pixel_hash
from shadergen.tables.jitter import alternating_table


def paraboloid_uv(v: np.ndarray) -> np.ndarray:
    """Map uv of unit directions v (..., 3) on their own hemisphere's paraboloid."""
    return v[..., :2] / (1 + np.abs(v[..., 2:3])) * 0.5 + 0.5


def _taps(inputs: dict, params: dict):
    """Per pixel and tap: the 2x2 texels' stored depth, their bilinear weights and the
    receiver depth -- (stored (H, W, 4, 4), weights (H, W, 4, 4), depth (H, W))."""
    p = inputs["position"][..., :3].astype(np.float64)
    smap = inputs["shadow_map"].astype(np.float64)
    h, w = p.shape[:2]
    th, tw = smap.shape[:2]
    d = p - np.asarray(params["light_pos"], np.float64)
    dist = np.linalg.norm(d, axis=-1)
    v = normalize(d)             # zero where P is the light (the dialect's safe_normalize)
    front = v[..., 2] <= 0
    uv = paraboloid_uv(v)
    depth = dist / params["far"] - params["bias"]
    x, y = pixel_grid(h, w)
    kk = params["patterns"]
    k = pattern_index(x, y, kk)
    jit = params["jitter_distance"] * (1 + 2 * (pixel_hash(x, y) - k / kk))
    offsets = alternating_table(kk, 4, "square_ring")[k]               # (H, W, 4, 2)
    tuv = uv[..., None, :] + offsets * jit[..., None, None]
    tx, ty = tuv[..., 0] * tw - 0.5, tuv[..., 1] * th - 0.5
    x0, y0 = np.floor(tx), np.floor(ty)
    fx, fy = tx - x0, ty - y0
    chan = np.where(front, 0, 1)[..., None]
    stored, weights = [], []
    for dx, dy, wgt in ((0, 0, (1 - fx) * (1 - fy)), (1, 0, fx * (1 - fy)),
                        (0, 1, (1 - fx) * fy), (1, 1, fx * fy)):
        xi = np.clip(x0 + dx, 0, tw - 1).astype(int)
        yi = np.clip(y0 + dy, 0, th - 1).astype(int)
        stored.append(smap[yi, xi, np.broadcast_to(chan, xi.shape)])
        weights.append(wgt)
    return np.stack(stored, -1), np.stack(weights, -1), depth


@reference("shadow_dp_pcf")
def shadow_dp_pcf(inputs: dict, params: dict) -> dict:
    """Visibility = mean over the pixel's 4 pattern taps of the bilinearly weighted depth
    tests (lit where stored distance >= biased receiver depth)."""
    stored, weights, depth = _taps(inputs, params)
    lit = (stored >= depth[..., None, None]).astype(np.float64)
    vis = np.sum(lit * weights, axis=(-1, -2)) / 4
    return {"shadow": np.stack([vis, vis, vis, np.ones_like(vis)], -1)}


def compare_margin(inputs: dict, params: dict) -> float:
    """Smallest |stored - depth| over every texel a tap weighs: how far the validation
    inputs keep each depth test from its discontinuity (float32 error is ~1e-7)."""
    stored, weights, depth = _taps(inputs, params)
    gap = np.abs(stored - depth[..., None, None])
    return float(np.min(np.where(weights > 0, gap, np.inf)))
