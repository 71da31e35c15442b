"""water_ns_advect (seed slide 84): semi-Lagrangian advection of last step's field on the
camera-centred grid and the objects' splashes (Stam 1999; Harris, GPU Gems 1 ch. 38), numpy
float64 from the formulas (shadergen/reference/water_ns.py states the discretisation)."""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference
from shadergen.reference.water_ns import cell_size, cell_world, sample_texel


@reference("water_ns_advect")
def water_ns_advect(inputs: dict, params: dict) -> dict:
    prev = inputs["prev"].astype(np.float64)
    h, w = prev.shape[:2]
    cell = cell_size(params["extent"], h, w)
    x, y = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    pos = np.stack([x, y], -1) + np.asarray(params["camera_motion"], float) / cell
    last = sample_texel(prev, pos)
    u0 = last[..., :2]
    dt = params["dt"]
    u = np.exp(-params["damping"] * dt) * sample_texel(prev, pos - dt * u0 / cell)[..., :2]
    eye = np.asarray(params["eye"], float)
    xz = cell_world(eye[[0, 2]], cell, h, w)
    s = inputs["splats"].astype(np.float64)
    for k in range(int(params["splat_count"])):
        c, r, plunge, v = s[0, k, :2], max(s[0, k, 2], 1e-3), s[0, k, 3], s[1, k, :2]
        d = xz - c
        g = np.exp(-np.sum(d * d, -1) / (r * r))[..., None]
        u = u + g * (v + plunge * d / r - u)
    return {"state": np.concatenate([u, last[..., 2:3], np.zeros((h, w, 1))], -1)}
