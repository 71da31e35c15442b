"""water_underwater's reference (Drobot, seed slides 86-98): the light from below the
surface, shadergen/reference/water_optics.py's underwater_light (our approximation of the
talk's appendix, stated in technique.toml's summary), written from the formulas (numpy
float64), never from the templates."""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference
from shadergen.reference.water_optics import WaterPixel, underwater_light


@reference("water_underwater")
def water_underwater(inputs: dict, params: dict) -> dict:
    px = WaterPixel(inputs, params)
    light, dist = underwater_light(px, params)
    rgb = np.where(px.water[..., None], light, px.bb[..., :3])
    return {"color": np.concatenate([rgb, np.where(px.water, dist, 0.0)[..., None]], -1)}
