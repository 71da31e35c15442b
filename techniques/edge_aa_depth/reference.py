"""edge_aa_depth's reference (Drobot slides 19-20), written from the formula: the depth/normal
edge detector with no flag, and the 3x3 tent blend.

    e = max over the 8 neighbours n of max(saturate(|z_n - z| / t_d - 1),
                                           saturate((1 - N.N_n) / t_n - 1))
    out = (1 - e) c + e tent(c),  tent = [1 2 1; 2 4 2; 1 2 1] / 16

Neighbours past the image edge are the edge pixel (clamped fetch), done here by padding.
"""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference, rgba


def _windows(a: np.ndarray):
    """(dx, dy, a shifted so that [y, x] holds a[y + dy, x + dx]) for the 3x3 neighbourhood,
    edge-clamped."""
    h, w = a.shape[:2]
    pad = np.pad(a, ((1, 1), (1, 1)) + ((0, 0),) * (a.ndim - 2), mode="edge")
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            yield dx, dy, pad[1 + dy:1 + dy + h, 1 + dx:1 + dx + w]


@reference("edge_aa_depth")
def edge_aa_depth(inputs: dict, params: dict) -> dict:
    """Edge weight from depth and normal discontinuities only; mix(c, tent(c), e)."""
    c = np.asarray(inputs["color"], np.float64)[..., :3]
    nd = np.asarray(inputs["normal_depth"], np.float64)
    td, tn = float(params["depth_threshold"]), float(params["normal_threshold"])
    e = np.zeros(nd.shape[:2])
    for _, _, q in _windows(nd):
        depth_edge = np.clip(np.abs(q[..., 3] - nd[..., 3]) / td - 1.0, 0.0, 1.0)
        normal_edge = np.clip((1.0 - np.einsum("...k,...k->...", nd[..., :3], q[..., :3]))
                              / tn - 1.0, 0.0, 1.0)
        e = np.maximum(e, np.maximum(depth_edge, normal_edge))
    tent = sum((2 - abs(dx)) * (2 - abs(dy)) * q for dx, dy, q in _windows(c)) / 16.0
    out = (1.0 - e[..., None]) * c + e[..., None] * tent
    return {"color": rgba(out), "edges": rgba(np.repeat(e[..., None], 3, -1))}
