"""water_fft_normal's input for validating the pass alone (in a frame the FFT chain computes
it): water_fft12, a finished field -- N^2 ifft2 (np.fft) of a Phillips spectrum
(shadergen/tables/water_fft.py, the default wind) from seeded Gaussian noise, packed as the
last butterfly writes it: rg = h + i dh/dx, ba = dh/dz + i 0, the N x N top-left, 0 elsewhere."""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator
from shadergen.tables.water_fft import FFT_SIZE, phillips, wave_numbers


@generator("water_fft12")
def water_fft12(w, h, rng):
    n = FFT_SIZE
    kx, kz = wave_numbers(n, 32.0)
    amp = np.sqrt(phillips(kx, kz, 6e-4, 4.0, 0.4, 0.1))
    spec = amp * (rng.standard_normal((n, n)) + 1j * rng.standard_normal((n, n)))
    spec[n // 2, :] = spec[:, n // 2] = 0.0
    hgt = n * n * np.fft.ifft2(spec).real                 # a real field: keep its real part
    spec = np.fft.fft2(hgt) / (n * n)                     # its Hermitian spectrum
    c1 = n * n * np.fft.ifft2(spec * (1.0 - kx))          # h + i dh/dx
    c2 = n * n * np.fft.ifft2(spec * 1j * kz)             # dh/dz
    out = np.zeros((h, w, 4))
    m = min(n, h), min(n, w)
    out[:m[0], :m[1]] = np.stack([c1.real, c1.imag, c2.real, c2.imag], -1)[:m[0], :m[1]]
    return out.astype(np.float32)
