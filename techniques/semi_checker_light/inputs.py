"""semi_checker_light's G-buffer input kinds: the checkerboard G-buffer as semi_checker_gbuffer
leaves it (phase 1: albedo 1 and the specular terms on the odd pixels sheet 1 covers, 0
elsewhere), from shadergen/inputs/semi_scene.py's fields (the background is the shared
semi_scene_color kind). In a frame the G-buffer comes from the G-buffer pass itself."""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator, rgba
from shadergen.inputs.semi_scene import coords, sheet_coverage, sheet_normal


def _written(w: int, h: int) -> np.ndarray:
    yy, xx = np.mgrid[0:h, 0:w]
    return ((((xx + yy) & 1) == 1) & (sheet_coverage(w, h, 1) > 0.5))[..., None]


def _specular(w: int, h: int) -> tuple[np.ndarray, np.ndarray]:
    x, y = coords(w, h)
    return 0.6 + 0.2 * np.sin(5.0 * x), 0.7 + 0.2 * np.cos(4.0 * y)


@generator("semi_checker_albedo")
def _albedo(w, h, rng):
    spec, _ = _specular(w, h)
    return np.where(_written(w, h), rgba(np.ones((h, w, 3)), spec), 0.0).astype(np.float32)


@generator("semi_checker_normal")
def _normal(w, h, rng):
    _, gloss = _specular(w, h)
    return np.where(_written(w, h), rgba(sheet_normal(w, h, 1) * 0.5 + 0.5, gloss),
                    0.0).astype(np.float32)
