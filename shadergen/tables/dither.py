"""The 2x2 ordered-dither thresholds of screen-door transparency (slide 17), declared once for
the template (`tables.screen_door_thresholds`), the edge-AA frame's generator and the tests.
"""
from __future__ import annotations

import numpy as np

from ..target import format_float
from . import table

# Slide 17, jitteredTransparency: jitterTable[(x % 2) + 2 (y % 2)].
SCREEN_DOOR_THRESHOLDS = (0.0, 0.26, 0.51, 0.76)


@table("screen_door_thresholds")
def screen_door_thresholds() -> list[str]:
    return [format_float(t) for t in SCREEN_DOOR_THRESHOLDS]


def screen_door_kept(x: np.ndarray, y: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """Pixels a screen-door surface of `alpha` keeps (float32 compare, as the shaders do)."""
    t = np.asarray(SCREEN_DOOR_THRESHOLDS, np.float32)[(x % 2) + 2 * (y % 2)]
    a = np.asarray(alpha, np.float32)
    return ~((t > a) | (a <= 0))
