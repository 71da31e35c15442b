"""Float64 reference of reflection_dual_paraboloid (Drobot, seed slides 27, 29), written from
the formulas of the sources (numpy float64), never from the templates:
- dual paraboloid: Heidrich & Seidel 1998, "View-independent environment maps": for a unit
  direction d, front map (d.z >= 0) at (x, y) = d.xy / (1 + d.z), back map at d.xy / (1 - d.z),
  both mapped to texture space by (x, y) * 1/2 + 1/2.
The glass surface, the mirror law and bilinear textures are shared helpers
(shadergen/reference/backbuffer.py, optics.py, texture.py).
"""
from __future__ import annotations

import numpy as np

from shadergen import camera
from shadergen.reference import reference
from shadergen.reference.backbuffer import Surface
from shadergen.reference.optics import reflect
from shadergen.reference.texture import sample_linear


@reference("reflection_dual_paraboloid")
def reflection_dual_paraboloid(inputs: dict, params: dict) -> dict:
    s = Surface(inputs)
    r = reflect(s.i, s.n)
    # view -> environment frame: the camera's orientation (shadergen/camera.py)
    re = r @ camera.rotation(params["env_yaw"], params["env_pitch"], params["env_roll"]).T
    front = re[..., 2] >= 0.0
    uv = re[..., :2] / (1.0 + np.abs(re[..., 2:3])) * 0.5 + 0.5
    env = np.where(front[..., None], sample_linear(inputs["env_front"], uv)[..., :3],
                   sample_linear(inputs["env_back"], uv)[..., :3])
    return s.compose(env * np.asarray(params["tint"], np.float64))
