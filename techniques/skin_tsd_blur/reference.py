"""skin_tsd_blur (slide 58; GPU Gems 3 ch. 14.4), numpy float64 from the formulas: pass s
(0-based, its source's alpha) of the chain adds v_g - v_{g-1}, g = s // 2, along u (s even) or
v (s odd), as skin_sss_texture_blur's step."""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference
from shadergen.reference.pixels import pixel_grid
from shadergen.reference.skin_tsd import blur7
from shadergen.tables.skin import tsd_increments


@reference("skin_tsd_blur")
def skin_tsd_blur(inputs: dict, params: dict) -> dict:
    src = inputs["source"]
    st = inputs["stretch"].astype(np.float64)
    h, w = src.shape[:2]
    x, y = pixel_grid(h, w)
    s = np.round(src[..., 3].astype(np.float64)).astype(int)
    inc = np.asarray(tsd_increments(), np.float64)[np.minimum(s // 2, 5)]
    vertical = s % 2 == 1
    step = np.sqrt(inc) * params["world_per_mm"] * np.where(vertical, st[..., 1], st[..., 0])
    out = blur7(src, (x + 0.5) / w, (y + 0.5) / h, step, vertical)
    return {"blurred": np.concatenate([out, (s + 1.0)[..., None]], -1)}
