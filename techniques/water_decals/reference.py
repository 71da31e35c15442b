"""water_decals' reference (Drobot, seed slide 96): decals blended on top of the water, lit
per vertex, written from the formulas (numpy float64), never from the templates."""
from __future__ import annotations

import numpy as np

from shadergen.reference import normalize, reference, rgba
from shadergen.reference.texture import sample_linear


@reference("water_decals")
def water_decals(inputs: dict, params: dict) -> dict:
    water = inputs["water"][..., :3].astype(np.float64)
    s = inputs["surface"].astype(np.float64)
    uv = (s[..., [0, 2]] - np.asarray(params["origin"], float)) / np.asarray(params["size"], float)
    on = (s[..., 3] > 0) & np.all((uv >= 0.0) & (uv <= 1.0), -1)
    d = sample_linear(inputs["decal"].astype(np.float64), uv)
    n = normalize(inputs["normal"][..., :3].astype(np.float64))
    ndl = np.clip(n @ normalize(np.asarray(params["sun_dir"], float)), 0.0, 1.0)[..., None]
    lit = d[..., :3] * (np.asarray(params["ambient"], float)
                        + np.asarray(params["sun_color"], float) * ndl)
    a = params["opacity"] * d[..., 3:4]
    return {"color": rgba(np.where(on[..., None], water * (1 - a) + lit * a, water))}
