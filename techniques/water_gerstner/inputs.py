"""water_gerstner's input (catalogue section 7, seed slides 78-81): the rest grid a
full-screen Gerstner pass evaluates, seen from above: a sea patch x in [-16, 16] m (left to
right), y in [-12, 12] m (bottom to top) over a bottom that rises towards a curved shoreline
near x ~ 8 (land beyond it)."""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator, rgba
from shadergen.inputs.water_scene import _centres

GRID_X, GRID_Y = (-16.0, 16.0), (-12.0, 12.0)


def sea_depth(x, y):
    """Depth of the bottom below the still surface (m; negative on land): 6 m at the left
    edge, rising 0.25 m per m with a 0.6 m wobble along y (a curved shoreline)."""
    return 2.0 - 0.25 * x + 0.6 * np.sin(0.35 * y)


@generator("water_grid")
def water_grid(w, h, rng):
    """r, g = rest position (x, y) on the still surface (m), b = depth to the sea bottom
    (m; negative on land: the shore fade-out), a = 1."""
    u, v = _centres(w, h)
    x = GRID_X[0] + (GRID_X[1] - GRID_X[0]) * u
    y = GRID_Y[0] + (GRID_Y[1] - GRID_Y[0]) * v
    return rgba(np.stack([x, y, sea_depth(x, y)], -1))
