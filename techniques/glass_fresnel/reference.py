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
from shadergen.reference.backbuffer import (Surface, glossy_backbuffer_reflection, project,
                                            pyramid_sample)
from shadergen.reference.optics import refract, schlick
from shadergen.reference.texture import sample_linear


def translucent_refraction(s: Surface, inputs: dict, params: dict, level) -> np.ndarray:
    """The masked refraction (GPU Gems 2 ch. 19's mask from level 0's depth at the refracted
    uv) with its colour from the pyramid at `level` (slides 31, 48)."""
    t = refract(s.i, s.n, 1.0 / params["ior"])
    uv = project(s.p + params["ray_length"] * t, params["proj"])
    mask = np.clip((s.depth - sample_linear(s.bg, uv)[..., 3]) / params["mask_softness"],
                   0.0, 1.0)[..., None]
    levels = [s.bg, inputs["level1"], inputs["level2"], inputs["level3"]]
    colour = pyramid_sample(levels, uv, np.broadcast_to(np.asarray(level, np.float64),
                                                        uv.shape[:-1]))
    return s.bg[..., :3] * mask + colour * (1.0 - mask)


@reference("glass_fresnel")
def glass_fresnel(inputs: dict, params: dict) -> dict:
    s = Surface(inputs)
    refr = translucent_refraction(s, inputs, params, 3.0 * params["translucency"]) * \
        np.asarray(params["tint"], np.float64)
    refl = glossy_backbuffer_reflection(s, inputs, params["roughness"])
    f = schlick(np.clip(-dot(s.n, s.i), 0.0, 1.0), params["ior"])[..., None]
    return s.compose(refr * (1.0 - f) + refl * f)
