"""Float64 reference of reflection_spheremap (Drobot, seed slides 27, 29): the back buffer as a
sphere map, glossy from its pyramid. The mirror law, the sphere-map coordinates (OpenGL 1.2
s2.10.4) and the pyramid lookup are the shared helpers of shadergen/reference/backbuffer.py,
written from the sources, never from the templates."""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference
from shadergen.reference.backbuffer import Surface, glossy_backbuffer_reflection


@reference("reflection_spheremap")
def reflection_spheremap(inputs: dict, params: dict) -> dict:
    s = Surface(inputs)
    refl = glossy_backbuffer_reflection(s, inputs, params["roughness"])
    return s.compose(refl * np.asarray(params["tint"], np.float64))
