"""The jittered gather the jitter_* references share (Drobot slides 6-13): the mean of
bilinear samples at per-pixel offsets, and the disc-table kind a technique's `poisson`
parameter picks (the tables: shadergen/tables/jitter.py).
"""
from __future__ import annotations

import numpy as np

from .pixels import bilinear


def table_kind(params: dict) -> str:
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
