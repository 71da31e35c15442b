"""Float64 reference of refraction_masked (Drobot, seed slides 27-28): refraction of the back
buffer with refraction masking. Snell's law, the projection and Sousa's masking are the shared
helpers of shadergen/reference/backbuffer.py (formulas and sources there), written from the
sources, never from the templates."""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference
from shadergen.reference.backbuffer import Surface, masked_refraction


@reference("refraction_masked")
def refraction_masked(inputs: dict, params: dict) -> dict:
    s = Surface(inputs)
    return s.compose(masked_refraction(s, params) * np.asarray(params["tint"], np.float64))
