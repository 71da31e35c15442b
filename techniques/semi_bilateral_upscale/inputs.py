"""semi_bilateral_upscale's input kinds (slide 41): the opaque scene's G-buffer and shaded
colour, generated at full and (scale 0.5) quarter resolution; the scene is
shadergen/inputs/semi_scene.py."""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator, rgba
from shadergen.inputs.semi_scene import scene


@generator("semi_scene_geom")
def _scene_geom(w, h, rng):
    """xyz = the opaque scene's unit normal, w = view depth (m)."""
    s = scene(w, h)
    return rgba(s["normal"], s["depth"])


@generator("semi_scene_id")
def _scene_id(w, h, rng):
    """r = object id (an integer stored exactly in float32)."""
    s = scene(w, h)
    return rgba(np.repeat(s["id"][..., None], 3, -1))


@generator("semi_scene_color")
def _scene_color(w, h, rng):
    """The shaded opaque scene (what the background / lighting buffer holds)."""
    return rgba(scene(w, h)["color"])
