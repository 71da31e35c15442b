"""RGBM8 decode, shared by the references that read an RGBM8 buffer (water_rgbm_decode, and
the planar reflection of water_surface and water_swamp).

Written from the formula (TECHNIQUES.md s7, slide 86), never from the templates: for a range
R, a stored (rgb', M) decodes to rgb = rgb' * M * R. The encode side is water_rgbm_encode's
reference (techniques/water_rgbm_encode/reference.py).
"""
from __future__ import annotations

import numpy as np


def rgbm_decode(rgbm: np.ndarray, r: float) -> np.ndarray:
    return rgbm[..., :3] * rgbm[..., 3:4] * r
