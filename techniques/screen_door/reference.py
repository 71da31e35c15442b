"""screen_door's reference (Drobot slides 14-18): the 2x2 ordered-dither kill.

The thresholds (slide 17's jitterTable) are declared once, in shadergen/tables/dither.py
(SCREEN_DOOR_THRESHOLDS, screen_door_kept): the template, this reference and the edge-AA
frame's generator read the same table.
"""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference
from shadergen.reference.pixels import pixel_grid
from shadergen.tables.dither import screen_door_kept


def screen_door_mask(alpha: np.ndarray, fade: float) -> np.ndarray:
    """True where the pixel survives: not (threshold > alpha), and alpha > 0. alpha x fade is
    one float32 multiply, as on the GPU, so the comparison sees the same float."""
    h, w = alpha.shape
    x, y = (c.astype(int) for c in pixel_grid(h, w))
    a = alpha.astype(np.float32) * np.float32(fade)
    return screen_door_kept(x, y, a)


@reference("screen_door")
def screen_door(inputs: dict, params: dict) -> dict:
    keep = screen_door_mask(inputs["alpha_map"][..., 0], params["fade"])
    albedo = inputs["albedo"][..., :3].astype(np.float64)
    out = np.concatenate([albedo, np.ones(keep.shape + (1,))], -1)
    return {"gbuffer": np.where(keep[..., None], out, 0.0)}
