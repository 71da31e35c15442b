"""Accurate backside translucency from the light's shadow depth map (slides 70-71; Green 2004,
GPU Gems ch. 16), numpy float64, written from the formulas of the sources, never from the
template: max(-N.L, 0) exp(-sigma t), t the way through the object from the dual-paraboloid
shadow map (Brabec et al. 2002).
"""
from __future__ import annotations

import numpy as np

from shadergen.reference import normalize, reference, rgba
from shadergen.reference.pixels import bilinear
from shadergen.reference.skin_common import _surface, _vec, transmit


def shadow_thickness(inputs: dict, params: dict) -> np.ndarray:
    """Distance through the object along the light vector: |P - light| minus the first-hit
    distance the dual-paraboloid map holds in that direction (bilinear, clamp to edge), >= 0."""
    _, p = _surface(inputs, params)
    d = p - _vec(params, "light_pos")
    dist = np.linalg.norm(d, axis=-1)
    v = normalize(d)             # zero where P is the light (the dialect's safe_normalize)
    s = v[..., :2] / (1.0 + np.abs(v[..., 2:3])) * 0.5 + 0.5     # Brabec et al. 2002
    sm = bilinear(inputs["shadow_map"], s[..., 0], s[..., 1])
    d_in = params["far"] * np.where(v[..., 2] <= 0, sm[..., 0], sm[..., 1])
    return np.maximum(dist - d_in, 0.0), v


def shadow_sensitivity(inputs: dict, params: dict) -> float:
    """Largest change of the output per texel of shadow-map uv on skin pixels with t > 0:
    sigma x output x the spread of the 4 map texels read, in metres (the tolerance's reason,
    techniques/skin_translucency_shadow/technique.toml, multiplies it by the uv error)."""
    _, p = _surface(inputs, params)
    d = p - _vec(params, "light_pos")
    v = normalize(d)
    s = v[..., :2] / (1.0 + np.abs(v[..., 2:3])) * 0.5 + 0.5
    sm = inputs["shadow_map"].astype(np.float64)
    h, w = sm.shape[:2]
    x0 = np.clip(np.floor(s[..., 0] * w - 0.5).astype(int), 0, w - 2)
    y0 = np.clip(np.floor(s[..., 1] * h - 0.5).astype(int), 0, h - 2)
    ch = np.where(v[..., 2] <= 0, 0, 1)
    q = np.stack([sm[y0 + j, x0 + i, ch] for i in (0, 1) for j in (0, 1)], -1)
    jump = params["far"] * (q.max(-1) - q.min(-1))
    out = skin_translucency_shadow(inputs, params)["translucency"][..., :3]
    sens = np.max(_vec(params, "sigma") * out, -1) * jump
    return float(np.max(np.where(shadow_thickness(inputs, params)[0] > 0, sens, 0.0)))


@reference("skin_translucency_shadow")
def skin_translucency_shadow(inputs: dict, params: dict) -> dict:
    n, _ = _surface(inputs, params)
    t, v = shadow_thickness(inputs, params)
    light = transmit(n, -v, _vec(params, "light_color"), _vec(params, "sigma"), t)
    mask = inputs["object_id"][..., 2:3].astype(np.float64)
    return {"translucency": rgba(_vec(params, "tint") * light * mask)}
