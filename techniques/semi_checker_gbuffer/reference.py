"""semi_checker_gbuffer's float64 reference (slides 39-40): a single layer written on a
checkerboard with albedo 1."""
from __future__ import annotations

import numpy as np

from shadergen.reference import normalize, reference
from shadergen.reference.semi_layers import f64, pixel_grid


@reference("semi_checker_gbuffer")
def semi_checker_gbuffer(inputs: dict, params: dict) -> dict:
    sn, sp = f64(inputs["surface_normal"]), f64(inputs["surface_specular"])
    h, w = sn.shape[:2]
    xx, yy = pixel_grid(h, w)
    drawn = (((xx + yy) % 2) == params["phase"]) & (sn[..., 3] >= 0.5)
    n = normalize(sn[..., :3])
    albedo = np.stack([np.ones((h, w))] * 3 + [sp[..., 0]], -1)
    normal = np.concatenate([n * 0.5 + 0.5, sp[..., 1:2]], -1)
    keep = drawn[..., None]
    return {"albedo": np.where(keep, albedo, 0.0), "normal": np.where(keep, normal, 0.0)}
