"""water_reflection_blur's reference (seed slide 86): the planar reflection's stronger
horizontal blur, a normalized 7 x 3 Gaussian with clamp to edge; numpy float64 from the
formula (technique.toml's summary), never from the template."""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference, rgba


@reference("water_reflection_blur")
def water_reflection_blur(inputs: dict, params: dict) -> dict:
    src = inputs["hdr"][..., :3].astype(np.float64)
    h, w = src.shape[:2]
    pad = np.pad(src, ((1, 1), (3, 3), (0, 0)), mode="edge")
    out, total = np.zeros_like(src), 0.0
    for j in range(-1, 2):
        for i in range(-3, 4):
            wt = np.exp(-i * i / (2 * params["blur_x"] ** 2) - j * j / (2 * params["blur_y"] ** 2))
            out += wt * pad[1 + j:1 + j + h, 3 + i:3 + i + w]
            total += wt
    return {"hdr": rgba(out / total)}
