"""Procedural inputs only reflection_dual_paraboloid reads (Drobot, seed slide 29):

- ``glass_env_front`` / ``glass_env_back``: a dual-paraboloid environment map of a sky
  (Heidrich & Seidel 1998 parameterisation, see ``paraboloid_direction``).

The rest of its inputs are the shared glass scene, shadergen/inputs/glass_scene.py.
"""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator, rgba


def sky(d: np.ndarray) -> np.ndarray:
    """Radiance of the environment in unit direction d (y up): ground, horizon, zenith, a soft
    sun, and faint meridian bands so reflections show rotation. Values stay <= ~2."""
    y = d[..., 1]
    up = 0.5 + 0.5 * np.tanh(3.0 * y)
    ground = np.array([0.28, 0.22, 0.16])
    horizon = np.array([0.95, 0.88, 0.75])
    zenith = np.array([0.18, 0.38, 0.85])
    skyc = horizon + (zenith - horizon) * np.clip(y, 0.0, 1.0)[..., None]
    rgb = ground + (skyc - ground) * up[..., None]
    sun_dir = np.array([0.48, 0.6, 0.64])
    sun_dir = sun_dir / np.linalg.norm(sun_dir)
    sun = np.exp(-np.sum((d - sun_dir) ** 2, -1) / 0.03)
    bands = 0.08 * np.sin(6.0 * d[..., 0]) * np.cos(4.0 * d[..., 2])
    return rgb + (1.2 * sun + bands)[..., None] * np.array([1.0, 0.92, 0.8])


def paraboloid_direction(w: int, h: int, front: bool) -> np.ndarray:
    """Unit direction stored at each texel of a dual-paraboloid map (Heidrich & Seidel 1998,
    "View-independent environment maps"): texel centre -> (x, y) in [-1, 1]^2, and
    d = (2x, 2y, +-(1 - x^2 - y^2)) / (1 + x^2 + y^2), front map z >= 0, back map z <= 0, so
    that the lookup is (x, y) = d.xy / (1 + |d.z|). Texels outside the unit disc repeat the
    rim direction, so bilinear taps at the rim stay on the environment."""
    x = (np.arange(w) + 0.5) / w * 2.0 - 1.0
    y = (np.arange(h) + 0.5) / h * 2.0 - 1.0
    xx, yy = np.meshgrid(x, y)
    r = np.sqrt(xx * xx + yy * yy)
    s = np.where(r > 1.0, 1.0 / np.maximum(r, 1e-12), 1.0)
    xx, yy = xx * s, yy * s
    r2 = xx * xx + yy * yy
    z = (1.0 - r2) * (1.0 if front else -1.0)
    return np.stack([2.0 * xx, 2.0 * yy, z], -1) / (1.0 + r2)[..., None]


@generator("glass_env_front")
def glass_env_front(w, h, rng):
    return rgba(sky(paraboloid_direction(w, h, True)), 1.0)


@generator("glass_env_back")
def glass_env_back(w, h, rng):
    return rgba(sky(paraboloid_direction(w, h, False)), 1.0)
