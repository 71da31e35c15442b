"""The chain's intermediate kinds for validating a pass alone (what skin_tsd_blur pass n
writes in a frame): skin_tsd_blur{n} = the texture-space irradiance box-blurred over a
footprint growing with n (a plausible stand-in: per-pass validation needs inputs of the
kind, the frame computes the real ones), a = n."""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator
from shadergen.tables.skin import TSD_PASSES
from shadergen.techniques.skin_sss_texture_blur.inputs import skin_texture_irradiance


def _blurred(n: int):
    def gen(w, h, rng):
        c = skin_texture_irradiance(w, h, rng).astype(np.float64)
        r = n // 2                            # box half-width in texels
        for axis in (0, 1):
            c = sum(np.roll(c, k, axis) for k in range(-r, r + 1)) / (2 * r + 1)
        c[..., 3] = n
        return c.astype(np.float32)
    gen.__qualname__ = f"skin_tsd_blur{n}"
    return gen


for _n in range(1, TSD_PASSES + 1):
    generator(f"skin_tsd_blur{_n}")(_blurred(_n))
