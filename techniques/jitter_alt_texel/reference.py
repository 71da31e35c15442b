"""jitter_alt_texel's reference (Drobot slides 8-9, 11): the alternating texel patterns,
written from the slides' description: the declared table (shadergen/tables/jitter.py), the
pattern the pixel position picks, nearest texels with clamp to edge."""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference
from shadergen.reference.pixels import pattern_index, pixel_grid
from shadergen.tables.jitter import alternating_table


@reference("jitter_alt_texel")
def jitter_alt_texel(inputs: dict, params: dict) -> dict:
    """out = (1/M) sum_j light(p + spacing T_k[j]), k = (x + y s) mod K."""
    light = inputs["light"].astype(np.float64)
    h, w = light.shape[:2]
    x, y = pixel_grid(h, w)
    k, m = params["patterns"], params["taps"]
    t = alternating_table(k, m, "texel")[pattern_index(x, y, k)]      # (H, W, M, 2)
    s = params["spacing"]
    out = 0.0
    for j in range(m):
        xi = np.clip(x + s * t[..., j, 0], 0, w - 1).astype(int)
        yi = np.clip(y + s * t[..., j, 1], 0, h - 1).astype(int)
        out = out + light[yi, xi]
    return {"blurred": out / m}
