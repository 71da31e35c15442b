"""water_caustics's reference (Drobot, seed slide 95): caustics on the bottom, our
approximation of the talk's (stated in technique.toml's summary), written from the formulas
(numpy float64), never from the templates."""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference
from shadergen.reference.texture import pixel_uv
from shadergen.reference.water_optics import Camera


# -- caustics (slide 95) ---------------------------------------------------------------------
def caustic_layer(q: np.ndarray) -> np.ndarray:
    """Bright lines where sin(x + 0.7 sin(0.8 y)) sin(y + 0.7 sin(0.9 x)) crosses zero."""
    a = np.sin(q[..., 0] + 0.7 * np.sin(0.8 * q[..., 1]))
    b = np.sin(q[..., 1] + 0.7 * np.sin(0.9 * q[..., 0]))
    return np.clip(1.0 - 3.0 * np.abs(a * b), 0.0, 1.0)


@reference("water_caustics")
def water_caustics(inputs: dict, params: dict) -> dict:
    bb = inputs["backbuffer"].astype(np.float64)
    h, w = bb.shape[:2]
    cam = Camera(params, h, w)
    q = cam.reconstruct(pixel_uv(h, w), bb[..., 3])
    below = np.maximum(-q[..., 1], 0.0)
    s = params["scale"]
    xz = q[..., [0, 2]] * s
    drift = np.asarray(params["drift"], float) * params["time"] * s
    turn = np.array([[0.5, -np.sqrt(0.75)], [np.sqrt(0.75), 0.5]])   # 60 degrees
    c = 0.5 * (caustic_layer(xz + drift[:2]) + caustic_layer(1.3 * xz @ turn.T + drift[2:]))
    light = (np.asarray(params["intensity"], float)
             * (c * np.clip(below / params["shore_fade"], 0.0, 1.0))[..., None]
             * np.exp(-np.asarray(params["extinction"], float) * below[..., None]))
    return {"color": np.concatenate([bb[..., :3] * (1.0 + light), bb[..., 3:]], -1)}
