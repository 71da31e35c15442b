"""water_fft_butterfly's reference (seed slide 84), numpy float64 from np.fft: pass s (its
`stage` input) takes the field from "s passes done" to "s + 1 passes done" -- along x for
s < log2 N, then along z (rows of the image: y) -- each state written as the interleaved
inverse DFTs of shadergen/reference/water_fft.py (`before` recovers the rows' samples,
`after` transforms them one level further), never as a butterfly."""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference
from shadergen.reference.water_fft import after, before, pack, unpack
from shadergen.tables.water_fft import FFT_LOG2, FFT_SIZE


@reference("water_fft_butterfly")
def water_fft_butterfly(inputs: dict, params: dict) -> dict:
    field = inputs["field"]
    shape = field.shape[:2]
    s = int(round(float(inputs["stage"][0, 0, 0])))
    axis, p = (1, s) if s < FFT_LOG2 else (0, s - FFT_LOG2)   # axis 1: x (columns)
    c1, c2 = unpack(field, FFT_SIZE)
    c1, c2 = (after(before(c, p, axis), p + 1, axis) for c in (c1, c2))
    stage = np.zeros(shape + (4,))
    stage[..., 0] = s + 1
    return {"result": pack(c1, c2, shape), "next_stage": stage}
