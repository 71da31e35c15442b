"""water_gerstner_mesh's reference (Drobot, seed slides 79-84): the Gerstner vertex program.

Positions and normals are water_gerstner's reference (its float64 Gerstner function from GPU
Gems 1 ch. 1, reused: one wave function). The tangent basis slide 84 passes on ("per vertex
tangent basis from gerstner wave simulation") is written from its definition: T = the grid's
+x axis with its component along the unit normal n removed (Gram-Schmidt), normalized;
bitangent = cross(n, T) (tangent.w = +1).
"""
from __future__ import annotations

import numpy as np

from shadergen.reference import normalize, reference, rgba


def tangent(n: np.ndarray) -> np.ndarray:
    """Unit tangent of unit normals n (..., 3): x - (x . n) n, normalized."""
    x = np.zeros_like(n)
    x[..., 0] = 1.0
    return normalize(x - n[..., :1] * n)


@reference("water_gerstner_mesh")
def water_gerstner_mesh(inputs: dict, params: dict) -> dict:
    # imported here: shadergen.reference imports every reference while water_gerstner's own
    # module may still be importing it (a test importing that module first)
    from shadergen.techniques.water_gerstner.reference import gerstner
    g = inputs["grid"].astype(np.float64)
    p, nrm, f = gerstner(g[..., :2], g[..., 2], params)
    n = normalize(nrm)
    return {"position": np.concatenate([p, f[..., None]], -1), "normal": rgba(n),
            "tangent": rgba(tangent(n))}


def shade(varyings: dict, params: dict) -> dict:
    """The geometry pass's fragment program on interpolated vertex outputs (H, W, 4):
    the G-buffer targets, written from the definitions (fragment.j2's doc)."""
    n = normalize(varyings["normal"][..., :3])
    t = varyings["tangent"][..., :3]
    t = normalize(t - np.sum(t * n, -1, keepdims=True) * n)
    return {"position": varyings["position"], "normal": rgba(n),
            "tangent": np.concatenate([t, varyings["tangent"][..., 3:]], -1)}
