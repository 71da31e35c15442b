"""edge_aa's reference (Drobot slides 19-20): edge AA with the screen-door hint."""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference


def _neighbour(a: np.ndarray, dx: int, dy: int) -> np.ndarray:
    """a at (x + dx, y + dy), clamped to the edge (what fetch does)."""
    h, w = a.shape[:2]
    yi = np.clip(np.arange(h) + dy, 0, h - 1)
    xi = np.clip(np.arange(w) + dx, 0, w - 1)
    return a[yi][:, xi]


@reference("edge_aa")
def edge_aa(inputs: dict, params: dict) -> dict:
    """Edge weight e: the largest over the 8 neighbours of the depth ramp, the normal ramp
    and (hint) the flag difference; output mix(c, 3x3 tent of c, e)."""
    c = inputs["color"][..., :3].astype(np.float64)
    nd = inputs["normal_depth"].astype(np.float64)
    flag = inputs["flags"][..., 0].astype(np.float64)
    n, z = nd[..., :3], nd[..., 3]
    e = np.zeros(z.shape)
    tent = np.zeros(c.shape)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            tent += (2 - abs(dx)) * (2 - abs(dy)) * _neighbour(c, dx, dy)
            ndn = _neighbour(nd, dx, dy)
            e_d = np.clip(np.abs(ndn[..., 3] - z) / params["depth_threshold"] - 1, 0, 1)
            e_n = np.clip((1 - np.sum(n * ndn[..., :3], -1)) / params["normal_threshold"] - 1,
                          0, 1)
            e = np.maximum(e, np.maximum(e_d, e_n))
            if params["hint"]:
                e = np.maximum(e, np.abs(_neighbour(flag, dx, dy) - flag))
    aa = c * (1 - e[..., None]) + tent / 16 * e[..., None]
    one = np.ones(z.shape + (1,))
    return {"color": np.concatenate([aa, one], -1),
            "edges": np.concatenate([np.repeat(e[..., None], 3, -1), one], -1)}
