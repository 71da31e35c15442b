"""Helpers several skin references share (Drobot slides 49-72), numpy float64, written from the
formulas of the cited sources, never from the templates:

- the surface and light vectors every skin reference reads;
- the specular terms of skin_ksk_specular and skin_cook_torrance: the Beckmann distribution
  as GPU Gems 3 ch. 14 (d'Eon & Luebke, listing 14-2) writes it,
  PHBeckmann(c, m) = exp(-tan^2(acos c) / m^2) / (m^2 c^4), Schlick 1994's F with
  F0 = 0.028, rho_s and m from the region map or the uniforms;
- backside translucency's transmission (slides 70-71; Green 2004, GPU Gems ch. 16):
  max(-N.L, 0) exp(-sigma t), shared by skin_translucency_thickness and
  skin_translucency_shadow.
"""
from __future__ import annotations

import numpy as np

from . import dot, normalize, rgba


def _vec(params: dict, name: str) -> np.ndarray:
    return np.asarray(params[name], np.float64)


def _surface(inputs: dict, params: dict):
    n = normalize(inputs["normal"][..., :3].astype(np.float64))
    p = inputs["position"][..., :3].astype(np.float64)
    return n, p


# skin_cook_torrance's and skin_ksk_specular's declared roughness range (technique.toml)
ROUGHNESS_RANGE = (0.1, 1.0)


def _rho_m(inputs: dict, params: dict):
    if params["use_map"]:
        # the map's roughness is held to the roughness parameter's declared range, as the
        # templates do: m = 0 (an 8-bit 0) is a mirror, whose Beckmann D has no value
        rmap = inputs["region_map"].astype(np.float64)
        return rmap[..., 0], np.clip(rmap[..., 1], *ROUGHNESS_RANGE)
    return np.float64(params["rho_s"]), np.float64(params["roughness"])


def beckmann(c: np.ndarray, m) -> np.ndarray:
    """exp(-tan^2(a) / m^2) / (m^2 cos^4 a), a = acos(c); 0 for c <= 0 (the limit c -> 0+)."""
    c = np.asarray(c, np.float64)
    safe = np.clip(c, 1e-300, 1.0)
    ta = np.tan(np.arccos(safe))
    with np.errstate(all="ignore"):         # c -> 0: exp(-inf) / 0, replaced by the limit 0
        d = np.exp(-(ta * ta) / (m * m)) / (m * m * safe ** 4)
    return np.where(c > 0, d, 0.0)


def schlick(v_h: np.ndarray, f0: float) -> np.ndarray:
    e = np.maximum(1.0 - v_h, 0.0) ** 5
    return e + f0 * (1.0 - e)


def _specular(fn, inputs: dict, params: dict) -> dict:
    n, p = _surface(inputs, params)
    v = normalize(_vec(params, "camera_pos") - p)
    l = normalize(_vec(params, "light_pos") - p)
    rho, m = _rho_m(inputs, params)
    s = fn(n, l, v, rho, m, params["f0"])
    return {"specular": rgba(s[..., None] * _vec(params, "light_color"))}


# -- backside translucency -------------------------------------------------------------------

def transmit(n, l, radiance, sigma, t) -> np.ndarray:
    """Light from behind: radiance max(-N.L, 0) exp(-sigma t), (H, W, 3)."""
    back = np.maximum(-dot(n, l), 0.0)[..., None]
    return radiance * back * np.exp(-sigma * np.asarray(t, np.float64)[..., None])
