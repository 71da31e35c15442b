"""semi_checker_resolve's float64 reference (slides 39-40): cross reconstruction (even pixel:
corners = light buffer, middle = background; odd: the reverse), manual blend."""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference, rgba
from shadergen.reference.semi_layers import f64, pixel_grid, shifted


def checker_reconstruct(accum: np.ndarray, phase: int) -> tuple[np.ndarray, np.ndarray]:
    """(light, background) rgb from a checkerboard accumulation buffer (slide 40)."""
    a = f64(accum)[..., :3]
    h, w = a.shape[:2]
    xx, yy = pixel_grid(h, w)
    cross = (shifted(a, 1, 0) + shifted(a, -1, 0) + shifted(a, 0, 1) + shifted(a, 0, -1)) / 4
    holds_light = (((xx + yy) % 2) == phase)[..., None]
    light = np.where(holds_light, a, cross)
    background = np.where(holds_light, cross, a)
    return light, background


@reference("semi_checker_resolve")
def semi_checker_resolve(inputs: dict, params: dict) -> dict:
    light, background = checker_reconstruct(inputs["accum"], params["phase"])
    m = f64(inputs["surface"])
    alpha = (m[..., 3] * params["opacity"])[..., None]
    color = background * (1.0 - alpha) + m[..., :3] * light * alpha
    return {"color": rgba(color), "light": rgba(light), "background": rgba(background)}
