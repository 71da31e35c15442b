"""The Navier-Stokes splash grid's inputs (seed slide 84) for validating each pass alone:
a smooth field of the kind each pass reads, where the frame computes the real ones. The grid
is laid over the water scene (shadergen/inputs/water_scene.py) at the techniques' defaults:
centred at the camera's x, z (0, 4), 32 m wide (water_ns_advect's `extent`).

- water_ns_splats: the splash list (shadergen/tables/water_ns.py SPLASHES) in its first texels;
- water_ns_prev, water_ns_advected, water_ns_jacobi{n}, water_ns_velocity: around each
  splash a Gaussian ring of outflow and swirl (rg, m/s) and a pressure bump (b), as a few
  steps of splashing leave them; the advected field carries 0.8 of the bump (last step's
  pressure, the warm start), n Jacobi iterations (a = n) 1 - 0.2 x 0.8^n of it, the
  projected field all of it.
"""
from __future__ import annotations

import numpy as np

from ..tables.water_ns import NS_JACOBI_ITERATIONS, SPLASHES
from . import generator

EYE_XZ, EXTENT = np.array([0.0, 4.0]), 32.0


def _field(w: int, h: int) -> tuple[np.ndarray, np.ndarray]:
    """(velocity (h, w, 2) m/s, pressure (h, w)) at the cell centres."""
    cell = np.array([EXTENT / w, EXTENT / h])
    x, y = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    xz = EYE_XZ + (np.stack([x, y], -1) - 0.5 * np.array([w, h])) * cell
    u, p = np.zeros((h, w, 2)), np.zeros((h, w))
    for c, r, plunge, v in SPLASHES:
        d = xz - np.asarray(c)
        big = 2.0 * r
        g = np.exp(-np.sum(d * d, -1) / (2 * big * big))[..., None]
        swirl = np.stack([-d[..., 1], d[..., 0]], -1)
        u += g * (plunge * d / big + 0.5 * swirl / big + np.asarray(v))
        p += 2.0 * plunge * g[..., 0]
    return u, p


def _state(w, h, pressure_share: float, n: int) -> np.ndarray:
    u, p = _field(w, h)
    return np.concatenate([u, pressure_share * p[..., None], np.full((h, w, 1), float(n))],
                          -1).astype(np.float32)


@generator("water_ns_splats")
def water_ns_splats(w, h, rng):
    out = np.zeros((h, w, 4), np.float32)
    for k, (c, r, plunge, v) in enumerate(SPLASHES[:w]):
        out[0, k] = (c[0], c[1], r, plunge)
        if h > 1:
            out[1, k, :2] = v
    return out


@generator("water_ns_prev")
def water_ns_prev(w, h, rng):
    return _state(w, h, 1.0, NS_JACOBI_ITERATIONS)


@generator("water_ns_velocity")
def water_ns_velocity(w, h, rng):
    return _state(w, h, 1.0, NS_JACOBI_ITERATIONS)


@generator("water_ns_advected")
def water_ns_advected(w, h, rng):
    return _state(w, h, 0.8, 0)


def _jacobi(n: int):
    def gen(w, h, rng):
        return _state(w, h, 1.0 - 0.2 * 0.8 ** n, n)
    gen.__qualname__ = f"water_ns_jacobi{n}"
    return gen


for _n in range(1, NS_JACOBI_ITERATIONS + 1):
    generator(f"water_ns_jacobi{_n}")(_jacobi(_n))
