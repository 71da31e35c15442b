"""hair_ward_selected's reference (Drobot slide 76): hair_ward_pass's formula (the back buffer
plus Ward from two lights and the camera) with the two lights read from the light list at the
indices of the selection."""
from __future__ import annotations

import numpy as np

from shadergen.reference import normalize, reference, rgba
from shadergen.reference.hair_strands import _f64, strand_frame, ward


@reference("hair_ward_selected")
def hair_ward_selected(inputs: dict, params: dict) -> dict:
    n, x = strand_frame(inputs["normal"], inputs["tangent"], None, {"direction": 0})
    p = _f64(inputs["position"][..., :3])
    v = normalize(_f64(params["camera_pos"]) - p)
    ax, ay = params["alpha_x"], params["alpha_y"]
    spec = _f64(params["camera_light"]) * ward(n, x, v, v, ax, ay)[..., None]
    for k in (0, 1):
        idx = np.round(_f64(inputs["selection"][..., k])).astype(int)
        pos, col = _f64(inputs["lights"][0, :, :3])[idx], _f64(inputs["lights"][1, :, :3])[idx]
        spec = spec + col * ward(n, x, normalize(pos - p), v, ax, ay)[..., None]
    back = _f64(inputs["back_buffer"][..., :3])
    hair = (inputs["normal"][..., 3] > 0)[..., None]
    return {"color": rgba(np.where(hair, back + params["rho_s"] * spec, back))}
