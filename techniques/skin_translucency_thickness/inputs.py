"""Quick translucency's input (Drobot slide 70): a thickness map of the G-buffer scene
(shadergen/inputs/gbuffer.py).

- ``skin_thickness_map``: a baked thickness map of the skin sphere (slide 70, "baked (xNormal)
  or done by artists"): r = thickness in metres (the sphere's chord along the view ray, our
  stand-in for a bake), a = skin mask.
"""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator, rgba
from shadergen.inputs.gbuffer import SKIN_ID, _scene, scene_thickness


@generator("skin_thickness_map")
def skin_thickness_map(w, h, rng):
    """r = thickness of the skin sphere in metres (its chord along the view ray, 0 elsewhere),
    g, b = 0, a = skin mask (1 on the skin sphere)."""
    _, _, ids, _ = _scene(w, h)
    skin = (ids == SKIN_ID).astype(float)
    t = scene_thickness(w, h, rng)[..., 0] * skin
    return rgba(np.stack([t, np.zeros_like(t), np.zeros_like(t)], -1), skin)
