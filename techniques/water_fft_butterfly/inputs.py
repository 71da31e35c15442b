"""water_fft_butterfly's inputs for validating one pass alone (in a frame the chain computes
them): water_fft{n}, n < 12, the field after n passes -- for the transform, any field is as
good as another: a random complex field (rg, ba) with the default spectrum's magnitudes
(|values| <= ~0.2) over the N x N top-left, 0 elsewhere -- and water_fft_stage{n}, r = n
everywhere. water_fft12, the finished field, is water_fft_normal's input (its inputs.py)."""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator
from shadergen.tables.water_fft import FFT_PASSES, FFT_SIZE


def _field(w, h, rng):
    out = np.zeros((h, w, 4))
    n = FFT_SIZE
    out[:n, :n] = rng.normal(0.0, 0.05, (min(n, h), min(n, w), 4))
    return out.astype(np.float32)


def _stage(n: int):
    def gen(w, h, rng):
        out = np.zeros((h, w, 4), np.float32)
        out[..., 0] = n
        return out
    gen.__qualname__ = f"water_fft_stage{n}"
    return gen


for _n in range(FFT_PASSES):
    generator(f"water_fft{_n}")(_field)
    generator(f"water_fft_stage{_n}")(_stage(_n))
