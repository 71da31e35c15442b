"""Float64 reference of translucency_lerp (Drobot, seed slide 48): the translucency lerp
between the back buffer and its blurred pyramid levels (the pyramid is pyramid_downsample's,
built once per scene; the same pyramid serves glossy reflection, slides 29, 48).

Written from the formulas (numpy float64), never from the templates:
- translucency: level = 3 * saturate(translucency * map); the colour is the linear blend of
  the two pyramid levels around that level (weight of level i = max(0, 1 - |level - i|)).
"""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference, rgba
from shadergen.reference.backbuffer import pyramid_sample
from shadergen.reference.texture import pixel_uv


@reference("translucency_lerp")
def translucency_lerp(inputs: dict, params: dict) -> dict:
    bg = inputs["backbuffer"].astype(np.float64)
    tmap = inputs["translucency_map"].astype(np.float64)
    h, w = bg.shape[:2]
    level = 3.0 * np.clip(params["translucency"] * tmap[..., 0], 0.0, 1.0)
    levels = [bg, inputs["level1"], inputs["level2"], inputs["level3"]]
    blurred = pyramid_sample(levels, pixel_uv(h, w), level) * np.asarray(params["tint"], np.float64)
    cov = tmap[..., 3:4]
    return {"color": rgba(bg[..., :3] * (1.0 - cov) + blurred * cov)}
