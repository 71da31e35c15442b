"""skin_sss_premask (slides 62-63), numpy float64 from the definition: the light buffer's
rgb times its skin bit (the LSB of the 8-bit alpha code), a = the bit."""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference


@reference("skin_sss_premask")
def skin_sss_premask(inputs: dict, params: dict) -> dict:
    light = inputs["light"].astype(np.float64)
    m = (np.round(light[..., 3] * 255.0).astype(int) % 2).astype(np.float64)[..., None]
    return {"masked": np.concatenate([light[..., :3] * m, m], -1)}
