"""jitter_disk_blur's reference (Drobot slides 6-7): the rotating-disk gather.

Written from the slides' description: offsets from the declared tables (a table is a constant
of the technique, declared in shadergen/tables/jitter.py), the per-pixel
rotation, and bilinear filtering as GL / OpenCL define it (texel centres at +0.5, clamp to
edge; GL 4.5 s8.14.2, OpenCL 1.2 s8.2).
"""
from __future__ import annotations

import numpy as np

from shadergen.reference import normalize, reference
from shadergen.reference.jitter_gather import gather, table_kind
from shadergen.reference.pixels import pixel_grid, pixel_hash
from shadergen.tables.jitter import disk_table


@reference("jitter_disk_blur")
def jitter_disk_blur(inputs: dict, params: dict) -> dict:
    """out = (1/N) sum_i light(uv + R d_i r / size), R the per-pixel rotation (slide 7)."""
    light = inputs["light"]
    h, w = light.shape[:2]
    x, y = pixel_grid(h, w)
    if params["noise_rotation"]:
        c = inputs["noise"][..., :2].astype(np.float64) * 2 - 1
        c = normalize(c)
        cos, sin = c[..., 0], c[..., 1]
    else:
        t = 2 * np.pi * pixel_hash(x, y)
        cos, sin = np.cos(t), np.sin(t)
    d = disk_table(params["taps"], table_kind(params))                 # (N, 2)
    rx = d[:, 0] * cos[..., None] - d[:, 1] * sin[..., None]           # (H, W, N)
    ry = d[:, 0] * sin[..., None] + d[:, 1] * cos[..., None]
    r = params["radius"]
    out = gather(light, (x + 0.5) / w, (y + 0.5) / h, np.stack([rx, ry], -1), (r / w, r / h))
    return {"blurred": out}
