"""Float64 reference of translucency_lerp (Drobot, seed slides 47-48): the refracted back
buffer diffused through its blurred pyramid levels, plus the material's SSS lighting term
(the pyramid is pyramid_downsample's, built once per scene; the same pyramid serves glossy
reflection, slides 29, 48).

Written from the formulas (numpy float64), never from the templates:
- refraction: glass_fresnel's masked refraction read through the pyramid
  (techniques/glass_fresnel/reference.py), level = 3 * saturate(translucency * map); the
  colour is the linear blend of the two pyramid levels around that level;
- lighting: scatter light_color saturate((N.L + wrap) / (1 + wrap)), wrap diffuse.
"""
from __future__ import annotations

import numpy as np

from shadergen.reference import dot, normalize, reference, rgba
from shadergen.reference.backbuffer import Surface
from shadergen.techniques.glass_fresnel.reference import translucent_refraction


@reference("translucency_lerp")
def translucency_lerp(inputs: dict, params: dict) -> dict:
    s = Surface(inputs)
    tmap = inputs["translucency_map"].astype(np.float64)
    level = 3.0 * np.clip(params["translucency"] * tmap[..., 0], 0.0, 1.0)
    diffused = translucent_refraction(s, inputs, params, level) * \
        np.asarray(params["tint"], np.float64)
    l = normalize(np.asarray(params["light_dir"], np.float64))
    w = params["wrap"]
    wrapped = np.clip((dot(s.n, l) + w) / (1.0 + w), 0.0, 1.0)[..., None]
    lit = np.asarray(params["scatter"]) * np.asarray(params["light_color"]) * wrapped
    cov = tmap[..., 3:4]
    covered = cov > 0.0
    rgb = np.where(covered, s.bg[..., :3] * (1.0 - cov) + (diffused + lit) * cov, s.bg[..., :3])
    return {"color": rgba(rgb)}
