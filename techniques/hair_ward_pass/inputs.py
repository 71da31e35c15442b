"""hair_ward_pass's input (catalogue section 6, seed slide 76): the back buffer the deferred
pass left on the hair scene of shadergen/inputs/hair_sheet.py."""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator, rgba
from shadergen.inputs.hair_sheet import HAIR_ALBEDO, SKIN_ALBEDO, _sheet, blinn_phong


@generator("hair_back_buffer")
def hair_back_buffer(w, h, rng):
    """The lit frame after deferred shading: rgb = Blinn-Phong lit hair (skin below the hair
    line), a = linear view depth (m)."""
    p, n, mask, z, _ = _sheet(w, h)
    albedo = np.where(mask[..., None], HAIR_ALBEDO, SKIN_ALBEDO)
    return rgba(blinn_phong(p, n, albedo), z)
