"""The frame's light list (slide 76's "most influential" lights are chosen from it): eight
point lights around the hair scene of shadergen/inputs/hair_sheet.py, stored in the first
texels of a texture at the output's size (a frame resource has a size relative to the frame):
texel (i, 0) = position (m), (i, 1) = radiance (linear RGB), a = 1; the rest 0."""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator

# (position, radiance): the hair sheet's two lights first, then six more around it
FRAME_LIGHTS = (
    ((2.0, 3.0, 4.0), (1.0, 0.95, 0.9)),
    ((-3.0, 1.0, 2.0), (0.2, 0.3, 0.6)),
    ((0.0, -2.5, 3.0), (0.6, 0.5, 0.4)),
    ((3.5, -1.0, 1.5), (0.9, 0.3, 0.2)),
    ((-1.5, 3.5, 1.0), (0.3, 0.8, 0.4)),
    ((0.5, 0.5, 6.0), (0.25, 0.25, 0.3)),
    ((-4.0, -3.0, 3.5), (1.2, 1.0, 0.8)),
    ((1.0, 4.5, -1.0), (2.0, 1.8, 1.5)),
)


@generator("frame_lights")
def frame_lights(w, h, rng):
    if w < len(FRAME_LIGHTS) or h < 2:
        raise ValueError(f"the light list needs at least {len(FRAME_LIGHTS)}x2 texels")
    out = np.zeros((h, w, 4), np.float32)
    for i, (p, c) in enumerate(FRAME_LIGHTS):
        out[0, i] = (*p, 1.0)
        out[1, i] = (*c, 1.0)
    return out


@generator("hair_light_selection")
def hair_light_selection(w, h, rng):
    """What hair_light_select writes in a frame, for validating hair_ward_pass alone: the two
    lights of FRAME_LIGHTS with the largest luminance / distance^2 at the hair object's
    default centre (0, 0, 0.55), r, g = their indices, b, a = those values; everywhere (the
    reading pass masks by its own hair mask)."""
    rec709 = np.array([0.2126, 0.7152, 0.0722])
    f = [float(np.dot(c, rec709)) / float(np.sum((np.array(p) - (0.0, 0.0, 0.55)) ** 2))
         for p, c in FRAME_LIGHTS]
    i1, i2 = sorted(range(len(f)), key=lambda i: (-f[i], i))[:2]
    return np.broadcast_to(np.array([i1, i2, f[i1], f[i2]], np.float32), (h, w, 4)).copy()
