"""semi_layers_resolve's float64 reference (slides 34-36): reconstruct a layer's lighting from
the valid samples of the neighbourhood, weighted, unless the pixel is the layer's own; blend
the layers back to front."""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference, rgba
from shadergen.reference.semi_layers import f64, pixel_grid, quad_position, shifted
from shadergen.tables.semi import LAYER_PATTERNS


def layers_reconstruct(accum: np.ndarray, pattern: int) -> list[np.ndarray]:
    """Each layer's lighting (rgb) from a 2x2-pattern light buffer (slide 36): the pixel's own
    sample where it belongs to the layer, else the mean of the layer's samples in the 3x3
    neighbourhood weighted by a tent of radius 2 ((2 - |dx|)(2 - |dy|) / 4)."""
    a = f64(accum)[..., :3]
    h, w = a.shape[:2]
    xx, yy = pixel_grid(h, w)
    owners = np.asarray(LAYER_PATTERNS[pattern][1])
    owner = owners[quad_position(xx, yy)]
    owner_pad = np.pad(owner, 1, mode="reflect")
    out = []
    for k in range(owners.max() + 1):
        num, den = np.zeros_like(a), np.zeros((h, w, 1))
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                weight = (2 - abs(dx)) * (2 - abs(dy)) / 4.0
                valid = owner_pad[1 + dy:1 + dy + h, 1 + dx:1 + dx + w] == k
                wv = (weight * valid)[..., None]
                num += wv * shifted(a, dx, dy)
                den += wv
        out.append(np.where((owner == k)[..., None], a, num / den))
    return out


@reference("semi_layers_resolve")
def semi_layers_resolve(inputs: dict, params: dict) -> dict:
    lights = layers_reconstruct(inputs["accum"], params["pattern"])
    color = f64(inputs["solid"])[..., :3] * lights[0]
    for k in range(1, len(lights)):        # back to front: layer 1 is the backmost
        m = f64(inputs[f"layer{k}"])
        alpha = m[..., 3:4]
        color = (1.0 - alpha) * color + alpha * m[..., :3] * lights[k]
    h, w = color.shape[:2]
    out = {"color": rgba(color)}
    for k in range(4):
        out[f"light{k}"] = rgba(lights[k]) if k < len(lights) else np.zeros((h, w, 4))
    return out
