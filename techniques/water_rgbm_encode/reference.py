"""water_rgbm_encode's reference (Drobot, seed slide 86): the RGBM8 HDR reflection buffer.

Written from the formula (TECHNIQUES.md s7, slide 86), never from the templates, nor from
shadergen/codecs.py (the same encoding, which the input generators store with): for a range R,
M = ceil(max(rgb / R) 255) / 255 (at least 1/255: black has no scale of its own), stored
(rgb / (R M), M) in an RGBA8 target, which rounds each channel to k/255; decoded
rgb = stored.rgb * M * R (shadergen/reference/rgbm.py).
"""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference
from shadergen.reference.rgbm import rgbm_decode


# -- RGBM8 -------------------------------------------------------------------------------
def rgbm_scale(rgb: np.ndarray, r: float) -> np.ndarray:
    """M = ceil(max(rgb / R) * 255) / 255, kept in [1/255, 1] (rgb beyond R saturates)."""
    k = np.ceil(np.max(rgb, axis=-1) / r * 255.0)
    return np.clip(k, 1.0, 255.0) / 255.0


def rgbm_encode(rgb: np.ndarray, r: float) -> np.ndarray:
    """What the encode pass writes (before the RGBA8 target rounds it): (rgb / (R M), M)."""
    m = rgbm_scale(rgb, r)
    return np.concatenate([np.clip(rgb / (r * m[..., None]), 0.0, 1.0), m[..., None]], -1)


def unorm8(x: np.ndarray) -> np.ndarray:
    """An RGBA8 target's store: round(255 x) / 255 of the clamped value (GL 4.5 s2.3.5.1)."""
    return np.round(np.clip(x, 0.0, 1.0) * 255.0) / 255.0


def rgbm_round_trip(rgb: np.ndarray, r: float) -> np.ndarray:
    """The HDR colour an RGBM8 buffer gives back: encode, store in 8 bits, decode."""
    return rgbm_decode(unorm8(rgbm_encode(rgb, r)), r)


@reference("water_rgbm_encode")
def water_rgbm_encode(inputs: dict, params: dict) -> dict:
    rgb = inputs["hdr"][..., :3].astype(np.float64)
    return {"rgbm": rgbm_encode(rgb, float(params["range"]))}
