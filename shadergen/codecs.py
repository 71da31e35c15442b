"""Storage encodings that input generation writes and engines read, neutral ground between
shadergen.inputs (which must not import a reference) and shadergen.reference.

- RGBM8 (TECHNIQUES.md s7, seed slide 86): for a range R, M = ceil(max(rgb / R) 255) / 255
  (at least 1/255: black has no scale of its own), stored (rgb / (R M), M) in an RGBA8 target,
  which rounds each channel to k/255. The water inputs store their reflection buffer with it
  (shadergen/inputs/water_scene.py). The reference of water_rgbm_encode
  (techniques/water_rgbm_encode/reference.py) is written from the same formula on its own,
  not from this module: a reference never shares code with the inputs it is checked on.
"""
from __future__ import annotations

import numpy as np


def rgbm_scale(rgb: np.ndarray, r: float) -> np.ndarray:
    """M = ceil(max(rgb / R) * 255) / 255, kept in [1/255, 1] (rgb beyond R saturates)."""
    k = np.ceil(np.max(rgb, axis=-1) / r * 255.0)
    return np.clip(k, 1.0, 255.0) / 255.0


def rgbm_encode(rgb: np.ndarray, r: float) -> np.ndarray:
    """What an encode pass writes (before the RGBA8 target rounds it): (rgb / (R M), M)."""
    m = rgbm_scale(rgb, r)
    return np.concatenate([np.clip(rgb / (r * m[..., None]), 0.0, 1.0), m[..., None]], -1)
