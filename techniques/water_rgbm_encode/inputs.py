"""water_rgbm_encode's input (catalogue section 7, seed slide 86): water_reflection_hdr, the
planar reflection buffer before encoding -- the same reflection of the water scene as
water_reflection_rgbm's (shadergen/inputs/water_scene.py), in HDR."""
from __future__ import annotations

from shadergen.inputs import generator, rgba
from shadergen.inputs.water_scene import _reflection


@generator("water_reflection_hdr")
def water_reflection_hdr(w, h, rng):
    """rgb = HDR radiance of the mirrored scene (0.03 .. ~7.5), a = 1."""
    return rgba(_reflection(w, h, rng))
