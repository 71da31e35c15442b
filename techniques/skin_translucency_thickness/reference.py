"""Quick backside translucency from a thickness map (slides 70-71; Green 2004, GPU Gems
ch. 16), numpy float64, written from the formulas of the sources, never from the template:
max(-N.L, 0) exp(-sigma t) per light, t from the thickness map.
"""
from __future__ import annotations

import numpy as np

from shadergen.reference import normalize, reference, rgba
from shadergen.reference.skin_common import _surface, _vec, transmit


@reference("skin_translucency_thickness")
def skin_translucency_thickness(inputs: dict, params: dict) -> dict:
    n, p = _surface(inputs, params)
    th = inputs["thickness"].astype(np.float64)
    total = 0.0
    for i in range(1, params["light_count"] + 1):
        l = normalize(_vec(params, f"light{i}_pos") - p)
        total = total + transmit(n, l, _vec(params, f"light{i}_color"), _vec(params, "sigma"),
                                 th[..., 0])
    return {"translucency": rgba(_vec(params, "tint") * total * th[..., 3:4])}
