"""jitter_alt_blur's reference (Drobot slides 6, 8-9): the alternating-pattern gather.

Written from the slides' description: patterns from the declared tables (a table is a
constant of the technique, declared in shadergen/tables/jitter.py), the pattern the pixel
position picks, and bilinear filtering as GL / OpenCL define it (texel centres at +0.5, clamp
to edge; GL 4.5 s8.14.2, OpenCL 1.2 s8.2).
"""
from __future__ import annotations

from shadergen.reference import reference
from shadergen.reference.jitter_gather import gather, table_kind
from shadergen.reference.pixels import pattern_index, pixel_grid
from shadergen.tables.jitter import alternating_table


@reference("jitter_alt_blur")
def jitter_alt_blur(inputs: dict, params: dict) -> dict:
    """out = (1/M) sum_j light(uv + P_k[j] r / size), k = (x + y s) mod K (slides 8-9)."""
    light = inputs["light"]
    h, w = light.shape[:2]
    x, y = pixel_grid(h, w)
    k = params["patterns"]
    table = alternating_table(k, params["taps"], table_kind(params))   # (K, M, 2)
    pattern = pattern_index(x, y, k)
    r = params["radius"]
    out = gather(light, (x + 0.5) / w, (y + 0.5) / h, table[pattern], (r / w, r / h))
    return {"blurred": out}
