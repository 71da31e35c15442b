"""hair_ward's reference (catalogue section 6, Drobot slides 73, 75): Ward's anisotropic
Gaussian (Ward 1992 eq. 5, computed from angles in shadergen/reference/hair_strands.py's
`ward`) in the strand frame the direction source picks."""
from __future__ import annotations

import numpy as np

from shadergen.reference import normalize, reference, rgba
from shadergen.reference.hair_strands import _f64, strand_frame, ward


@reference("hair_ward")
def hair_ward(inputs: dict, params: dict) -> dict:
    n, x = strand_frame(inputs["normal"], inputs["tangent"], inputs["direction_map"], params)
    p = _f64(inputs["position"][..., :3])
    v = normalize(_f64(params["camera_pos"]) - p)
    l = normalize(_f64(params["light_pos"]) - p)
    w = ward(n, x, l, v, params["alpha_x"], params["alpha_y"])
    spec = params["rho_s"] * w[..., None] * _f64(params["light_color"])
    hair = (inputs["normal"][..., 3] > 0)[..., None]
    return {"specular": rgba(np.where(hair, spec, 0.0))}
