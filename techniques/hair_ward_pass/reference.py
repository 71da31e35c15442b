"""hair_ward_pass's reference (catalogue section 6, Drobot slide 76): the back buffer plus
Ward (Ward 1992 eq. 5, shadergen/reference/hair_strands.py's `ward`) from the 2 lights and
from the camera treated as a light (L = V), on the geometry tangent's strand frame."""
from __future__ import annotations

import numpy as np

from shadergen.reference import normalize, reference, rgba
from shadergen.reference.hair_strands import _f64, strand_frame, ward


@reference("hair_ward_pass")
def hair_ward_pass(inputs: dict, params: dict) -> dict:
    n, x = strand_frame(inputs["normal"], inputs["tangent"], None, {"direction": 0})
    p = _f64(inputs["position"][..., :3])
    v = normalize(_f64(params["camera_pos"]) - p)
    ax, ay = params["alpha_x"], params["alpha_y"]
    spec = _f64(params["camera_light"]) * ward(n, x, v, v, ax, ay)[..., None]
    for k in (1, 2):
        l = normalize(_f64(params[f"light{k}_pos"]) - p)
        spec = spec + _f64(params[f"light{k}_color"]) * ward(n, x, l, v, ax, ay)[..., None]
    back = _f64(inputs["back_buffer"][..., :3])
    hair = (inputs["normal"][..., 3] > 0)[..., None]
    return {"color": rgba(np.where(hair, back + params["rho_s"] * spec, back))}
