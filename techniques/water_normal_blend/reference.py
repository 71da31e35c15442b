"""water_normal_blend's reference (seed slide 84), numpy float64 from the geometry: each moving
map's normal from a periodic bilinear lookup, the maps combined by rotating each onto the
normal so far (the rotation taking z to it, Rodrigues' formula: what reoriented normal mapping
computes), then put into the per-vertex basis."""
from __future__ import annotations

import numpy as np

from shadergen.reference import normalize, reference
from shadergen.reference.texture import sample_wrapped
from shadergen.reference.water_normals import rotate_z_to, to_vertex_basis


@reference("water_normal_blend")
def water_normal_blend(inputs: dict, params: dict) -> dict:
    surf = inputs["surface"].astype(np.float64)
    nv = inputs["normal"].astype(np.float64)
    xz, t = surf[..., [0, 2]], float(params["time"])
    r = None
    for k in range(int(params["maps"])):
        ang = params["direction"][k]
        shift = params["speed"][k] * t * np.array([np.cos(ang), np.sin(ang)])
        tex = inputs["detail_a" if k % 2 == 0 else "detail_b"]
        d = sample_wrapped(tex, (xz - shift) / params["tile"][k])[..., :3] * 2.0 - 1.0
        d[..., :2] *= params["strength"][k]
        d[..., 2] = np.maximum(d[..., 2], 0.0)             # a map never points inward
        d = normalize(d)
        r = d if r is None else rotate_z_to(r, d)
    n = to_vertex_basis(r, normalize(nv[..., :3]))
    water = surf[..., 3:4] > 0.0
    return {"normal": np.concatenate([np.where(water, n, nv[..., :3]), nv[..., 3:4]], -1)}
