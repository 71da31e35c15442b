"""Texture lookups of the references, in float64, with the conventions every target's runner
and sampler use (docs/precision.md): texel centres at +0.5, clamp to edge, row 0 = pixel y 0."""
from __future__ import annotations

import numpy as np


def sample_linear(tex: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Bilinear sample of tex (H, W, C) at normalized uv (..., 2), clamp to edge, float64."""
    tex = np.asarray(tex, np.float64)
    h, w = tex.shape[:2]
    x = uv[..., 0] * w - 0.5
    y = uv[..., 1] * h - 0.5
    x0, y0 = np.floor(x), np.floor(y)
    fx, fy = (x - x0)[..., None], (y - y0)[..., None]
    xi0 = np.clip(x0, 0, w - 1).astype(int)
    xi1 = np.clip(x0 + 1, 0, w - 1).astype(int)
    yi0 = np.clip(y0, 0, h - 1).astype(int)
    yi1 = np.clip(y0 + 1, 0, h - 1).astype(int)
    return ((1 - fx) * (1 - fy) * tex[yi0, xi0] + fx * (1 - fy) * tex[yi0, xi1]
            + (1 - fx) * fy * tex[yi1, xi0] + fx * fy * tex[yi1, xi1])


def pixel_uv(h: int, w: int) -> np.ndarray:
    """(h, w, 2) normalized pixel-centre coordinates."""
    u = (np.arange(w) + 0.5) / w
    v = (np.arange(h) + 0.5) / h
    uu, vv = np.meshgrid(u, v)
    return np.stack([uu, vv], -1)


def sample_wrapped(tex: np.ndarray, uv: np.ndarray, n: tuple[int, int] | None = None
                   ) -> np.ndarray:
    """Bilinear sample, float64, of a tile that repeats in both directions: the texture's
    top-left n = (width, height) texels (default: all of it) at tile coordinate uv (..., 2)
    (1 = one tile; texel centres at +0.5, every index taken modulo n)."""
    tex = np.asarray(tex, np.float64)
    w, h = n or (tex.shape[1], tex.shape[0])
    x = (uv[..., 0] % 1.0) * w - 0.5
    y = (uv[..., 1] % 1.0) * h - 0.5
    x0, y0 = np.floor(x), np.floor(y)
    fx, fy = (x - x0)[..., None], (y - y0)[..., None]
    xi0, xi1 = x0.astype(int) % w, (x0.astype(int) + 1) % w
    yi0, yi1 = y0.astype(int) % h, (y0.astype(int) + 1) % h
    return ((1 - fx) * (1 - fy) * tex[yi0, xi0] + fx * (1 - fy) * tex[yi0, xi1]
            + (1 - fx) * fy * tex[yi1, xi0] + fx * fy * tex[yi1, xi1])
