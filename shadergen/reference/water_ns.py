"""The Navier-Stokes splash grid of the water references (seed slide 84), numpy float64:
stable fluids (Stam 1999, "Stable Fluids", SIGGRAPH) in the discretisation Harris runs on the
GPU (GPU Gems 1 ch. 38, "Fast Fluid Dynamics Simulation on the GPU"), written from those
formulas, never from the templates:

- grid: one cell per texel, centred at the camera's x, z, `extent` metres wide, so cell =
  extent / size per axis; cell (i, j) is world x = eye.x + (i + 0.5 - w / 2) cell.x, z alike
  along j (row j = texel row j). Velocity in m/s (world x, z), pressure in (m/s) cells;
- semi-Lagrangian advection: u(x) = exp(-damping dt) u_prev(x - dt u_prev(x) / cell), both
  samples bilinear with texel centres at +0.5;
- splashes: u += exp(-|x - c|^2 / r^2) (v + plunge (x - c) / r - u), the object's velocity
  and outward push imposed under a Gaussian of its radius;
- pressure: N Jacobi iterations of the 5-point Poisson equation lap p = div u, with div by
  half central differences, p_0 = last step's pressure (a warm start); projection
  u -= grad p (half central differences);
- boundary: every lookup clamps to the edge (np.pad "edge"), a zero-gradient, open
  boundary for velocity and pressure alike (what a texture's clamp-to-edge fetch gives).
"""
from __future__ import annotations

import numpy as np

from .texture import sample_linear


def cell_size(extent: float, h: int, w: int) -> np.ndarray:
    return np.array([extent / w, extent / h])


def cell_world(eye_xz, cell, h: int, w: int) -> np.ndarray:
    """(h, w, 2) world (x, z) of every cell centre."""
    x, y = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    return np.asarray(eye_xz, float) + (np.stack([x, y], -1) - 0.5 * np.array([w, h])) * cell


def sample_texel(tex: np.ndarray, pos: np.ndarray) -> np.ndarray:
    """Bilinear sample at texel-space positions pos (..., 2) (centres at +0.5), clamped."""
    h, w = tex.shape[:2]
    return sample_linear(tex, pos / np.array([w, h]))


def neighbours(a: np.ndarray):
    """(left, right, below, above) of every texel, clamped to the edge."""
    p = np.pad(a, ((1, 1), (1, 1), (0, 0)), mode="edge")
    return p[1:-1, :-2], p[1:-1, 2:], p[:-2, 1:-1], p[2:, 1:-1]


def divergence(u: np.ndarray) -> np.ndarray:
    """(h, w): half central differences of velocity (..., 0:2), per cell."""
    l, r, b, t = neighbours(u[..., :2])
    return 0.5 * ((r[..., 0] - l[..., 0]) + (t[..., 1] - b[..., 1]))


def jacobi(u: np.ndarray, p: np.ndarray) -> np.ndarray:
    """One Jacobi iteration of lap p = div u (5-point stencil): the new p (h, w)."""
    l, r, b, t = neighbours(p[..., None])
    return 0.25 * (l + r + b + t)[..., 0] - 0.25 * divergence(u)


def project(u: np.ndarray, p: np.ndarray) -> np.ndarray:
    """u - grad p, half central differences: the new velocity (h, w, 2)."""
    l, r, b, t = neighbours(p[..., None])
    return u[..., :2] - 0.5 * np.concatenate([r - l, t - b], -1)


def grid_pos(xz: np.ndarray, eye_xz, cell, h: int, w: int) -> np.ndarray:
    """World (x, z) -> texel-space position on the grid centred at eye_xz."""
    return (xz - np.asarray(eye_xz, float)) / cell + 0.5 * np.array([w, h])
