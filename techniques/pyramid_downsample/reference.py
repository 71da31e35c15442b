"""Float64 reference of pyramid_downsample (Drobot, seed slides 29, 48): one level of the back
buffer's hierarchical downscale-and-blur pyramid. The level's formula (the [1, 3, 3, 1] / 8
tent or the 2x2 box, clamp to edge) is shadergen/pyramid.py's ``downsample``, shared with the
generators of the pyramid_level inputs; written from the formula, never from the templates."""
from __future__ import annotations

from shadergen.pyramid import downsample
from shadergen.reference import reference, rgba


@reference("pyramid_downsample")
def pyramid_downsample(inputs: dict, params: dict) -> dict:
    return {"level": rgba(downsample(inputs["source"][..., :3], bool(params["tent"])))}
