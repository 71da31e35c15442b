"""The water normal sources' shared reference steps (seed slide 84), float64 from the
geometry: the rotation taking the surface's z axis to a normal (Rodrigues' formula: what
reoriented normal mapping computes, Barre-Brisebois and Hill 2012) and the per-vertex basis."""
from __future__ import annotations

import numpy as np

from . import normalize


def rotate_z_to(n1: np.ndarray, v: np.ndarray) -> np.ndarray:
    """v rotated by the smallest rotation taking (0, 0, 1) to the unit vector n1 (..., 3):
    about the axis z x n1 by the angle between them (Rodrigues), n1 = z: v unchanged."""
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, n1)
    s = np.linalg.norm(axis, axis=-1, keepdims=True)          # sin of the angle
    c = n1[..., 2:3]                                            # cos of the angle
    k = np.where(s > 1e-300, axis / np.maximum(s, 1e-300), 0.0)
    kv = np.sum(k * v, -1, keepdims=True)
    return v * c + np.cross(k, v) * s + k * kv * (1.0 - c)


def to_vertex_basis(nt: np.ndarray, nv: np.ndarray) -> np.ndarray:
    """Tangent-space nt (x along world +x, y along +z, z out) in the basis of the unit
    vertex normal nv (y up): T = +x minus its part along nv, normalized; B = T x nv."""
    t = normalize(np.array([1.0, 0.0, 0.0]) - nv[..., 0:1] * nv)
    b = np.cross(t, nv)
    return normalize(nt[..., 0:1] * t + nt[..., 1:2] * b + nt[..., 2:3] * nv)
