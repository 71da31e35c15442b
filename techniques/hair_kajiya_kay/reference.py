"""hair_kajiya_kay's reference (catalogue section 6, Drobot slides 73, 75), written from the
sources:

- Kajiya & Kay, "Rendering fur with three dimensional textures", SIGGRAPH 1989: a strand's
  specular is cos^e of the angle between the view direction and the cone of reflection
  around the fibre, i.e. sin(T, H)^e in the half-vector form.
- Scheuermann, "Hair Rendering and Shading", GDC 2004: two lobes, each with its own tangent
  shifted along the normal (T' = normalize(T + shift N)) and exponent, and the directional
  attenuation smoothstep(-1, 0, T.H); the second lobe modulated by a sparkle mask.

The reference computes these from angles (arccos), not from the template's dot-product form,
so a slip in either shows up as a difference. The strand frame is shared with the Ward
techniques (shadergen/reference/hair_strands.py).
"""
from __future__ import annotations

import numpy as np

from shadergen.reference import dot, normalize, reference, rgba
from shadergen.reference.hair_strands import _f64, strand_frame


def kajiya_kay_lobe(t, h, e):
    """smoothstep(-1, 0, cos th) sin(th)^e with th = the angle between unit T and H."""
    th = np.arccos(np.clip(dot(t, h), -1.0, 1.0))
    c = np.cos(th)
    s = np.clip(c + 1.0, 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s) * np.sin(th) ** e


@reference("hair_kajiya_kay")
def hair_kajiya_kay(inputs: dict, params: dict) -> dict:
    n, x = strand_frame(inputs["normal"], inputs["tangent"], inputs["direction_map"], params)
    p = _f64(inputs["position"][..., :3])
    v = normalize(_f64(params["camera_pos"]) - p)
    l = normalize(_f64(params["light_pos"]) - p)
    h = normalize(l + v)
    s = _f64(inputs["tangent"][..., 3])[..., None]
    t1 = normalize(x + (params["shift1"] + s) * n)
    t2 = normalize(x + (params["shift2"] + s) * n)
    m = 1.0 + params["sparkle"] * (_f64(inputs["spec_mask"][..., 0]) - 1.0)
    spec = (_f64(params["color1"]) * kajiya_kay_lobe(t1, h, params["exponent1"])[..., None]
            + _f64(params["color2"]) * (m * kajiya_kay_lobe(t2, h, params["exponent2"]))[..., None])
    spec = params["intensity"] * spec * _f64(params["light_color"])
    hair = (inputs["normal"][..., 3] > 0)[..., None]
    return {"specular": rgba(np.where(hair, spec, 0.0))}
