"""hair_smart_blur's reference (catalogue section 6, Drobot slide 74: "post smart blurring"
of the dithered hair)."""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference, rgba


def _f64(a):
    return np.asarray(a, np.float64)


def _at(a, dx, dy):
    """a at (x + dx, y + dy), clamped to the edge as fetch does."""
    h, w = a.shape[:2]
    return a[np.clip(np.arange(h) + dy, 0, h - 1)][:, np.clip(np.arange(w) + dx, 0, w - 1)]


@reference("hair_smart_blur")
def hair_smart_blur(inputs: dict, params: dict) -> dict:
    """3x3 tent over the pixels with a hair pixel in their 3x3; a neighbour q of p weighs
    ramp(|z_q - z_p|) on the same layer (both hair or both not), ramp of how far q lies in
    front of p when p is hair (a hole must be behind it), and of how far p lies in front of
    q when q is hair; ramp(d) = 1 up to d = t, linear to 0 at 2t."""
    c = _f64(inputs["color"][..., :3])
    z, hair = _f64(inputs["depth"][..., 0]), inputs["depth"][..., 1] > 0.5
    t = params["depth_threshold"]
    ramp = lambda d: np.clip(2.0 - d / t, 0.0, 1.0)     # noqa: E731
    acc, wsum, near = np.zeros(c.shape), np.zeros(z.shape), np.zeros(z.shape, bool)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            zq, hq = _at(z, dx, dy), _at(hair, dx, dy)
            near |= hq
            w = np.where(hq == hair, ramp(np.abs(zq - z)),
                         np.where(hair, ramp(z - zq), ramp(zq - z)))
            w = w * (2 - abs(dx)) * (2 - abs(dy))
            acc += w[..., None] * _at(c, dx, dy)
            wsum += w
    return {"color": rgba(np.where(near[..., None], acc / wsum[..., None], c))}
