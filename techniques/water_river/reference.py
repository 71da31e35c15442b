"""water_river's reference (Drobot, seed slide 106): river water's moving surface and foam,
written from the formulas (numpy float64), never from the templates: two phases of a cycle
half a cycle apart (the flow-map scheme, Vlachos 2010, "Water Flow in Portal 2"), each the
ripple octaves (shadergen/reference/ripples.py) advected along the path's flow, weighted by
1 - |1 - 2 phase|; the slopes blended; foam from the path's amount, speed and curvature."""
from __future__ import annotations

import numpy as np

from shadergen.reference import normalize, reference
from shadergen.reference.ripples import ripples

AMPLITUDE_SUM = 1.85       # the octaves' amplitude ratios summed: |h| <= 1.85 ripple_height


@reference("water_river")
def water_river(inputs: dict, params: dict) -> dict:
    s = inputs["surface"].astype(np.float64)
    flow = inputs["river_flow"].astype(np.float64)
    water = s[..., 3] > 0
    xz, v = s[..., [0, 2]], flow[..., :2]
    t, cycle = (float(np.float32(params[n])) for n in ("time", "cycle"))
    height, length = params["ripple_height"], params["ripple_length"]
    ph0 = (t / cycle) % 1.0
    ph1 = (ph0 + 0.5) % 1.0
    w0 = 1.0 - abs(1.0 - 2.0 * ph0)
    s0, h0 = ripples(xz - v * (ph0 * cycle), 0.0, height, length, 0.0)
    s1, h1 = ripples(xz - v * (ph1 * cycle), 0.0, height, length, 0.0)
    slope, hgt = w0 * s0 + (1 - w0) * s1, w0 * h0 + (1 - w0) * h1
    n = normalize(np.stack([-slope[..., 0], np.ones(hgt.shape), -slope[..., 1]], -1))
    speed = np.linalg.norm(v, axis=-1)
    amount = np.clip(flow[..., 2] * (speed / params["foam_speed"]
                                     + params["bend_foam"] * np.abs(flow[..., 3])), 0.0, 1.0)
    pattern = np.clip(0.5 + hgt / (2 * AMPLITUDE_SUM * float(np.float32(height))), 0.0, 1.0)
    zero = np.zeros(hgt.shape)
    normal = np.where(water[..., None], np.concatenate([n, hgt[..., None]], -1),
                      [0.0, 1.0, 0.0, 0.0])
    foam = np.stack([np.where(water, amount * pattern, 0.0), zero, zero, np.ones(hgt.shape)], -1)
    return {"normal": normal, "foam": foam}
