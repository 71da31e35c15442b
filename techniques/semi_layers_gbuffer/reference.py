"""semi_layers_gbuffer's float64 reference (slide 34): a 2x2 quad carries 2 layers 75:25 or
50:50, 3 layers 50:25:25, 4 layers 25:25:25:25 (shadergen/tables/semi.py LAYER_PATTERNS)."""
from __future__ import annotations

import numpy as np

from shadergen.reference import normalize, reference
from shadergen.reference.semi_layers import f64, pixel_grid, quad_position
from shadergen.tables.semi import LAYER_PATTERNS


@reference("semi_layers_gbuffer")
def semi_layers_gbuffer(inputs: dict, params: dict) -> dict:
    sn, sp = f64(inputs["surface_normal"]), f64(inputs["surface_specular"])
    h, w = sn.shape[:2]
    xx, yy = pixel_grid(h, w)
    owner = np.asarray(LAYER_PATTERNS[params["pattern"]][1])[quad_position(xx, yy)]
    drawn = ((owner == params["layer"]) & (sn[..., 3] >= 0.5))[..., None]
    n = normalize(sn[..., :3])
    albedo = np.concatenate([np.ones((h, w, 3)), sp[..., 0:1]], -1)
    normal = np.concatenate([n * 0.5 + 0.5, sp[..., 1:2]], -1)
    return {"albedo": np.where(drawn, albedo, 0.0), "normal": np.where(drawn, normal, 0.0)}
