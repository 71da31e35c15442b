"""Texture-space diffusion (slide 58; GPU Gems 3 ch. 14.4), numpy float64, written from the
formulas of the source, never from the template: one stretch-corrected separable Gaussian step.
"""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference, rgba
from shadergen.reference.pixels import pixel_grid
from shadergen.reference.skin_tsd import blur7


@reference("skin_sss_texture_blur")
def skin_sss_texture_blur(inputs: dict, params: dict) -> dict:
    """One separable step of GPU Gems 3 ch. 14.4's chain: 7 bilinear taps sigma_uv apart along
    u or v, sigma_uv = sqrt(variance) world_per_mm stretch, weights the unit-bin masses of
    N(0, 1) (listing 14-5's curve, renormalised)."""
    tex = inputs["irradiance"]
    st = inputs["stretch"].astype(np.float64)
    h, w = tex.shape[:2]
    x, y = pixel_grid(h, w)
    u, v = (x + 0.5) / w, (y + 0.5) / h
    vertical = bool(params["vertical"])
    step = np.sqrt(params["variance"]) * params["world_per_mm"] * st[..., int(vertical)]
    return {"blurred": rgba(blur7(tex, u, v, step, vertical))}
