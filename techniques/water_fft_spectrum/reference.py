"""water_fft_spectrum's reference (Tessendorf 2001, eqs. 25, 26, 36, 37, 40-42), numpy float64
from the formulas: shadergen/reference/water_fft.py's spectrum, packed as the pass writes it."""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference
from shadergen.reference.water_fft import pack, spectrum
from shadergen.tables.water_fft import FFT_SIZE


@reference("water_fft_spectrum")
def water_fft_spectrum(inputs: dict, params: dict) -> dict:
    noise = inputs["noise"]
    c1, c2 = spectrum(noise, params, FFT_SIZE)
    shape = noise.shape[:2]
    return {"spectrum": pack(c1, c2, shape), "stage": np.zeros(shape + (4,))}
