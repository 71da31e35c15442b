"""Hand-made inputs the semi-transparent G-buffer writes' tests share."""
from __future__ import annotations

import numpy as np


def full_coverage(w, h):
    """A sheet covering every pixel: normal +z (a = 1, covered), specular 0.5."""
    n = np.zeros((h, w, 4), np.float32)
    n[..., 2] = 1.0
    n[..., 3] = 1.0          # covered everywhere
    return {"surface_normal": n, "surface_specular": np.full((h, w, 4), 0.5, np.float32)}
