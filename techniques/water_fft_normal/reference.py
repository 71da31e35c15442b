"""water_fft_normal's reference (seed slide 84; Tessendorf 2001 eq. 20), numpy float64: the
periodic bilinear lookup of the field at the pixel's surface point, the normal of the slopes,
put into the per-vertex basis."""
from __future__ import annotations

import numpy as np

from shadergen.reference import normalize, reference
from shadergen.reference.texture import sample_wrapped
from shadergen.reference.water_normals import to_vertex_basis
from shadergen.tables.water_fft import FFT_SIZE


@reference("water_fft_normal")
def water_fft_normal(inputs: dict, params: dict) -> dict:
    surf = inputs["surface"].astype(np.float64)
    nv = inputs["normal"].astype(np.float64)
    n = FFT_SIZE
    f = sample_wrapped(inputs["field"], surf[..., [0, 2]] / params["patch"] + 0.5 / n, (n, n))
    nt = normalize(np.stack([-f[..., 1], -f[..., 2], np.ones(f.shape[:-1])], -1))
    out = to_vertex_basis(nt, normalize(nv[..., :3]))
    water = surf[..., 3:4] > 0.0
    return {"normal": np.concatenate([np.where(water, out, nv[..., :3]),
                                      np.where(water, nv[..., 3:4] + f[..., :1],
                                               nv[..., 3:4])], -1)}
