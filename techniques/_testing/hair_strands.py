"""Hand-made inputs the hair techniques' tests share: flat strands with chosen tangents, one
angle per pixel column (W x H), and the Ward techniques' tilted-normal set."""
from __future__ import annotations

import numpy as np

from shadergen import api

W, H = 181, 2                      # one angle per pixel column, two rows (not square)


def flat(tangent_xyz, shift=0.0, normal=(0.0, 0.0, 1.0)):
    """Normal n everywhere (hair mask 1), position 0, the given tangents (H, W, 3)."""
    n = np.broadcast_to(np.array([*normal, 1.0]), (H, W, 4))
    t = np.concatenate([tangent_xyz, np.full((H, W, 1), shift)], -1)
    return {"normal": n, "position": np.zeros((H, W, 3)), "tangent": t,
            "direction_map": np.full((H, W, 3), 0.5), "spec_mask": np.ones((H, W, 1))}


def ward_inputs(tangent_ang):
    """Normals tilted across the row (so H.N varies), the given tangent angle about each."""
    tilt = np.broadcast_to(np.linspace(-0.6, 0.6, W), (H, W))
    n = np.stack([np.sin(tilt), np.zeros_like(tilt), np.cos(tilt)], -1)
    b = np.broadcast_to([0.0, 1.0, 0.0], n.shape)
    t0 = np.cross(b, n)                                  # perpendicular to n, in the xz plane
    t = np.cos(tangent_ang) * t0 + np.sin(tangent_ang) * b
    inp = flat(t)
    del inp["spec_mask"]
    inp["normal"] = np.concatenate([n, np.ones((H, W, 1))], -1)
    # the normals as the techniques read them (stored float16), made unit
    nq = api.prepare_inputs("hair_ward", inp)[0]["normal"][..., :3].astype(float)
    return inp, nq / np.linalg.norm(nq, axis=-1, keepdims=True)
