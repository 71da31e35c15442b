"""The parameter values a shader receives: every float component as float32 (a uniform is
float32; a constant's literal parses to the nearest float32). The float64 references are fed
these, not the decimal values of the scene, so they compute what the GPU is asked to compute
(at t = 600 s a decimal speed's rounding alone moves a Gerstner phase by 2e-4 rad; an eye 7 km
away rounds by 2.4e-4 m). Used by validation and the stress alike."""
from __future__ import annotations

import numpy as np

from .catalog import Technique

FLOAT_TYPES = ("float", "vec2", "vec3", "vec4", "color")


def as_float32(t: Technique, params: dict) -> dict:
    """`params` with every float component of `t`'s float parameters rounded to float32."""
    out = dict(params)
    for n, p in t.params.items():
        if p.type in FLOAT_TYPES and n in out:
            v = out[n]
            out[n] = [float(np.float32(c)) for c in v] if isinstance(v, (list, tuple)) \
                else float(np.float32(v))
    return out
