"""Cook-Torrance skin specular, numpy float64, written from the formulas of the sources, never
from the template: Cook & Torrance 1982, R = F D G / (pi (N.L)(N.V)), D the Beckmann
distribution as GPU Gems 3 ch. 14 writes it, G = min(1, 2 (N.H)(N.V) / (V.H),
2 (N.H)(N.L) / (V.H)); Schlick 1994 for F.
"""
from __future__ import annotations

import numpy as np

from shadergen.reference import dot, normalize, reference
from shadergen.reference.skin_common import _specular, beckmann, schlick


def cook_torrance(n, l, v, rho_s, m, f0=0.028) -> np.ndarray:
    """rho_s R(L, V) N.L with R = F D G / (pi (N.L)(N.V)) (Cook & Torrance 1982)."""
    n_l, n_v = dot(n, l), dot(n, v)
    h = normalize(l + v)
    n_h, v_h = dot(n, h), dot(v, h)
    ok = (n_l > 0) & (n_v > 0)
    with np.errstate(divide="ignore", invalid="ignore"):   # V.H = 0 only where not ok
        g = np.minimum(1.0, np.minimum(2 * n_h * n_v / v_h, 2 * n_h * n_l / v_h))
        r = schlick(v_h, f0) * beckmann(n_h, m) * g / (np.pi * n_l * n_v)
    return np.where(ok, rho_s * r * n_l, 0.0)


@reference("skin_cook_torrance")
def skin_cook_torrance(inputs: dict, params: dict) -> dict:
    return _specular(cook_torrance, inputs, params)
