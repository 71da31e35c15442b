"""water_ns_jacobi (seed slide 84): one Jacobi iteration of the pressure Poisson equation
(Stam 1999; Harris, GPU Gems 1 ch. 38.3), numpy float64 from the formulas
(shadergen/reference/water_ns.py states the discretisation)."""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference
from shadergen.reference.water_ns import jacobi


@reference("water_ns_jacobi")
def water_ns_jacobi(inputs: dict, params: dict) -> dict:
    s = inputs["state"].astype(np.float64)
    p = jacobi(s, s[..., 2])
    return {"state": np.concatenate([s[..., :2], p[..., None], s[..., 3:] + 1.0], -1)}
