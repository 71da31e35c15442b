"""Water tables the templates, references and tests share.

swamp_ripples: the swamp's own surface (seed slide 102, "different surface normals"): three
slow ripple octaves of still, thick water -- amplitude and wavelength relative to the first
one's (ripple_height, ripple_length) and the direction D = (cos a, sin a) in the (x, z)
plane. Broad and shallow, not the ocean's wind waves: each octave about half the previous
one's wavelength and amplitude, directions apart so no crest pattern repeats along a line.
Rounded to float32 once: the folded literals and the reference read the same numbers.
"""
from __future__ import annotations

import math

import numpy as np

from ..target import format_float
from . import table

# (amplitude ratio, wavelength ratio, direction angle in rad)
_SWAMP_RIPPLES = ((1.0, 1.0, 0.4), (0.55, 0.47, 2.3), (0.3, 0.23, -1.1))


def swamp_ripple_octaves() -> list[tuple[float, float, float, float]]:
    """(amplitude ratio, wavelength ratio, D.x, D.z) per octave, float32 values."""
    return [tuple(float(np.float32(v)) for v in (a, r, math.cos(ang), math.sin(ang)))
            for a, r, ang in _SWAMP_RIPPLES]


@table("swamp_ripples")
def swamp_ripples() -> list[tuple[str, str, str, str]]:
    """The octaves spelled as dialect literals, for a template's unrolled loop."""
    return [tuple(format_float(v) for v in o) for o in swamp_ripple_octaves()]
