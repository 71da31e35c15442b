"""water_muddy's input (seed slide 105): water_skybox, the skybox cube as its six faces side by
side (techniques/_lib/water_skybox.j2 states the layout: face k = +x, -x, +y, -y, +z, -z,
fw = floor(width / 6) texels wide, texel i at s = i / (fw - 1), GL's face coordinates): a sky
over the water scene, bright at the horizon, deep blue at the zenith, a broad HDR sun glow
towards the scene's sun, dark ground below the horizon."""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator, rgba

SUN = np.array([0.15, 0.3, -1.0]) / np.linalg.norm([0.15, 0.3, -1.0])


def face_direction(k: int, s: np.ndarray, t: np.ndarray) -> np.ndarray:
    """GL cube map table 8.19 inverted: face k, (s, t) in [0, 1] -> unit direction."""
    sc, tc, one = 2.0 * s - 1.0, 2.0 * t - 1.0, np.ones_like(s)
    d = [np.stack([one, -tc, -sc], -1), np.stack([-one, -tc, sc], -1),
         np.stack([sc, one, tc], -1), np.stack([sc, -one, -tc], -1),
         np.stack([sc, -tc, one], -1), np.stack([-sc, -tc, -one], -1)][k]
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def sky(d: np.ndarray) -> np.ndarray:
    y = d[..., 1:2]
    up = np.clip((y + 0.1) / 1.1, 0.0, 1.0)
    up = up * up * (3 - 2 * up)            # smooth (C1) everywhere: no kink at the horizon
    air = np.array([0.9, 0.85, 0.75]) * (1 - up) + np.array([0.25, 0.45, 0.85]) * up
    t = np.clip((y + 0.1) / 0.15, 0.0, 1.0)
    ground = np.array([0.15, 0.13, 0.1])
    col = ground + (air - ground) * t * t * (3 - 2 * t)
    glow = np.exp(-8.0 * (1.0 - np.clip(d @ SUN, -1.0, 1.0)))[..., None]
    return col + 2.5 * glow * np.array([1.0, 0.9, 0.7])


@generator("water_skybox")
def water_skybox(w, h, rng):
    fw = max(w // 6, 2)
    out = np.zeros((h, w, 3))
    t = (np.arange(h) / max(h - 1, 1))[:, None] * np.ones((1, fw))
    s = np.ones((h, 1)) * (np.arange(fw) / (fw - 1))[None, :]
    for k in range(6):
        if (k + 1) * fw <= w:
            out[:, k * fw:(k + 1) * fw] = sky(face_direction(k, s, t))
    out[:, 6 * fw:] = out[:, 6 * fw - 1:6 * fw] if 6 * fw <= w else 0.0   # unused columns
    return rgba(out)
