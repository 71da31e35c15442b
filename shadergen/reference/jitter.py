"""Jittering references (Drobot slides 6-13): rotating-disk and alternating-pattern gathers.

Written from the slides' description: offsets from the declared tables (a table is a constant
of the technique, declared in shadergen/tables/jitter.py), the per-pixel
rotation, and bilinear filtering as GL / OpenCL define it (texel centres at +0.5, clamp to
edge; GL 4.5 s8.14.2, OpenCL 1.2 s8.2).
"""
from __future__ import annotations

import numpy as np

from ..tables.jitter import alternating_table, disk_table
from . import reference
from .pixels import bilinear, pattern_index, pixel_grid, pixel_hash

def _kind(params: dict) -> str:
    return "poisson" if params["poisson"] else "uniform"


def gather(tex: np.ndarray, u: np.ndarray, v: np.ndarray, offsets: np.ndarray,
           scale: tuple[float, float]) -> np.ndarray:
    """Mean of linear samples at (u, v) + offsets[..., i, :] * scale; offsets (H, W, N, 2)."""
    acc = 0.0
    n = offsets.shape[-2]
    for i in range(n):
        acc = acc + bilinear(tex, u + offsets[..., i, 0] * scale[0],
                             v + offsets[..., i, 1] * scale[1])
    return acc / n


@reference("jitter_disk_blur")
def jitter_disk_blur(inputs: dict, params: dict) -> dict:
    """out = (1/N) sum_i light(uv + R d_i r / size), R the per-pixel rotation (slide 7)."""
    light = inputs["light"]
    h, w = light.shape[:2]
    x, y = pixel_grid(h, w)
    if params["noise_rotation"]:
        c = inputs["noise"][..., :2].astype(np.float64) * 2 - 1
        c = c / np.linalg.norm(c, axis=-1, keepdims=True)
        cos, sin = c[..., 0], c[..., 1]
    else:
        t = 2 * np.pi * pixel_hash(x, y)
        cos, sin = np.cos(t), np.sin(t)
    d = disk_table(params["taps"], _kind(params))                      # (N, 2)
    rx = d[:, 0] * cos[..., None] - d[:, 1] * sin[..., None]           # (H, W, N)
    ry = d[:, 0] * sin[..., None] + d[:, 1] * cos[..., None]
    r = params["radius"]
    out = gather(light, (x + 0.5) / w, (y + 0.5) / h, np.stack([rx, ry], -1), (r / w, r / h))
    return {"blurred": out}


@reference("jitter_alt_blur")
def jitter_alt_blur(inputs: dict, params: dict) -> dict:
    """out = (1/M) sum_j light(uv + P_k[j] r / size), k = (x + y s) mod K (slides 8-9)."""
    light = inputs["light"]
    h, w = light.shape[:2]
    x, y = pixel_grid(h, w)
    k = params["patterns"]
    table = alternating_table(k, params["taps"], _kind(params))        # (K, M, 2)
    pattern = pattern_index(x, y, k)
    r = params["radius"]
    out = gather(light, (x + 0.5) / w, (y + 0.5) / h, table[pattern], (r / w, r / h))
    return {"blurred": out}
