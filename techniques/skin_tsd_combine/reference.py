"""skin_tsd_combine (slide 58; GPU Gems 3 ch. 14.4-14.5), numpy float64 from the formula:
out = sum_i w_i tex_i(uv) on skin, w_i the profile's RGB weights (Table 14-1), 0 elsewhere."""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference, rgba
from shadergen.reference.pixels import bilinear
from shadergen.tables.skin import WEIGHTS


@reference("skin_tsd_combine")
def skin_tsd_combine(inputs: dict, params: dict) -> dict:
    t = inputs["uv"].astype(np.float64)
    out = sum(WEIGHTS[i] * bilinear(inputs[f"gauss{i}"], t[..., 0], t[..., 1])[..., :3]
              for i in range(6))
    skin = t[..., 2:3] > 0.5
    return {"diffused": np.where(skin, rgba(out), 0.0)}
