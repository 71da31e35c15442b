"""water_ns_project (seed slide 84): the projection u -= grad p (Stam 1999; Harris, GPU Gems
1 ch. 38.3), numpy float64 from the formulas (shadergen/reference/water_ns.py states the
discretisation)."""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference
from shadergen.reference.water_ns import project


@reference("water_ns_project")
def water_ns_project(inputs: dict, params: dict) -> dict:
    s = inputs["state"].astype(np.float64)
    return {"velocity": np.concatenate([project(s, s[..., 2]), s[..., 2:]], -1)}
