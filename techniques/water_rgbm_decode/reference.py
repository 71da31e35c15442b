"""water_rgbm_decode's reference (Drobot, seed slide 86): the RGBM8 decode,
rgb = stored.rgb * M * R (shadergen/reference/rgbm.py, from the formula, never from the
templates)."""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference, rgba
from shadergen.reference.rgbm import rgbm_decode


@reference("water_rgbm_decode")
def water_rgbm_decode(inputs: dict, params: dict) -> dict:
    rgbm = inputs["rgbm"].astype(np.float64)
    return {"hdr": rgba(rgbm_decode(rgbm, float(params["range"])))}
