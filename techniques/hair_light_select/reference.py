"""hair_light_select's reference (Drobot slide 76), numpy float64 from the definition: the
influence lum(c_i) / |p_i - C|^2 of every light of the list on the object centred at C, the two
largest (ties to the lower index), written to every hair pixel."""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference

REC709 = np.array([0.2126, 0.7152, 0.0722])


def influences(lights: np.ndarray, centre, count: int) -> np.ndarray:
    """(count,) influence of each light on the object."""
    d = lights[0, :count, :3].astype(np.float64) - np.asarray(centre, np.float64)
    return (lights[1, :count, :3].astype(np.float64) @ REC709) / np.sum(d * d, -1)


@reference("hair_light_select")
def hair_light_select(inputs: dict, params: dict) -> dict:
    f = influences(inputs["lights"], params["object_centre"], params["light_count"])
    i1, i2 = np.argsort(-f, kind="stable")[:2]               # ties: the lower index first
    sel = np.array([i1, i2, f[i1], f[i2]], np.float64)
    hair = (inputs["normal"][..., 3] > 0)[..., None]
    return {"selection": np.where(hair, sel, 0.0)}
