"""skin_sss_screen's own input: the light buffer premultiplied by its skin bit, what
skin_sss_premask computes in a frame (rgb m, a = m, m the LSB of the 8-bit alpha, slide 63)."""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator
from shadergen.inputs.gbuffer import light_buffer


@generator("skin_masked_light")
def skin_masked_light(w, h, rng):
    """The light_buffer scene (no noise: its values do not depend on rng) with rgb zeroed
    outside the skin and a = the skin bit."""
    light = light_buffer(w, h, rng).astype(np.float64)
    m = (np.round(light[..., 3] * 255.0).astype(int) % 2).astype(np.float64)[..., None]
    return np.concatenate([light[..., :3] * m, m], -1).astype(np.float32)
