"""water_fft_spectrum's input (seed slide 84; Tessendorf 2001 eq. 42): the seeded Gaussian noise
h0(k) is drawn from -- rg = independent standard normal real and imaginary parts xi_r, xi_i
per texel, b = 0, a = 1. The seed is validation's (--seed), so a run is reproducible."""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator, rgba


@generator("water_fft_noise")
def water_fft_noise(w, h, rng):
    xi = rng.standard_normal((h, w, 2))
    return rgba(np.concatenate([xi, np.zeros((h, w, 1))], -1))
