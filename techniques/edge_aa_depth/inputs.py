"""edge_aa_depth's input (Drobot slide 20, "put discontinuities in depth"): the normal/depth
G-buffer of edge_aa's frame as a screen-door pass that offsets its depth would leave it.

The frame is edge_aa's (shadergen/inputs/screen_door_frame.py: a wall at 4 m, an opaque sphere, a
screen-door leaf 3 cm in front of the wall in four alpha bands); its colour is edge_aa's
`transparency_simple_frame`, read unchanged. What differs is the depth the leaf wrote: on
every pixel the screen-door kill kept (edge_aa's flag = 1), the linear depth is DEPTH_BIAS
nearer than the surface, while the killed pixels keep the wall's depth behind them. So a kept
pixel is >= DEPTH_BIAS + 3 cm from any killed neighbour, a depth step an edge detector sees
whatever the leaf's real distance to the wall; at DEPTH_BIAS = 0.25 m it is past twice the
default depth_threshold (0.1 m), where edges are full (e = 1) and the tent blends the 2x2
dither into its exact mean. Normals are left as they are.
"""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator
from shadergen.inputs.screen_door_frame import (transparency_simple_flags,
                                                transparency_simple_normal_depth)

DEPTH_BIAS = 0.25        # m, towards the camera, on the screen-door surface's kept pixels


def biased_normal_depth(w, h, rng, bias: float = DEPTH_BIAS) -> np.ndarray:
    """edge_aa's normal/depth with the kept screen-door pixels' depth reduced by `bias`
    (bias = 0: exactly edge_aa's transparency_simple_normal_depth)."""
    nd = np.array(transparency_simple_normal_depth(w, h, rng), np.float64)
    kept = transparency_simple_flags(w, h, rng)[..., 0] > 0.5
    nd[..., 3] = np.where(kept, nd[..., 3] - bias, nd[..., 3])
    return nd.astype(np.float32)


@generator("edge_aa_depth_normal_depth")
def edge_aa_depth_normal_depth(w, h, rng):
    """rgb = unit view-space normal, a = linear view depth (m), the screen-door leaf's kept
    pixels DEPTH_BIAS (0.25 m) nearer than the leaf."""
    return biased_normal_depth(w, h, rng)
