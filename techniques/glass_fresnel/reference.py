"""Float64 reference of glass_fresnel (Drobot, seed slides 27-29, 31): the Fresnel mix of the
masked refraction and the glossy back-buffer reflection, written from the formulas of the
sources (numpy float64), never from the templates:
- Fresnel: Schlick 1994, F = F0 + (1 - F0)(1 - cos theta)^5, F0 = ((n - 1) / (n + 1))^2.
The refraction and reflection are the shared helpers of shadergen/reference/backbuffer.py
(formulas and sources there), Schlick's F is shadergen/reference/optics.py's.
"""
from __future__ import annotations

import numpy as np

from shadergen.reference import dot, reference
from shadergen.reference.backbuffer import Surface, glossy_backbuffer_reflection, masked_refraction
from shadergen.reference.optics import schlick


@reference("glass_fresnel")
def glass_fresnel(inputs: dict, params: dict) -> dict:
    s = Surface(inputs)
    refr = masked_refraction(s, params) * np.asarray(params["tint"], np.float64)
    refl = glossy_backbuffer_reflection(s, inputs, params["roughness"])
    f = schlick(np.clip(-dot(s.n, s.i), 0.0, 1.0), params["ior"])[..., None]
    return s.compose(refr * (1.0 - f) + refl * f)
