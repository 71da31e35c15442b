"""KSK skin specular (Kelemen & Szirmay-Kalos 2001 as GPU Gems 3 ch. 14, d'Eon & Luebke,
listing 14-2, writes it), numpy float64, written from the formulas of the source, never from the
template: PHBeckmann(c, m) = exp(-tan^2(acos c) / m^2) / (m^2 c^4), Schlick F with F0 = 0.028,
spec = N.L rho_s max(PH F / dot(h, h), 0), h = L + V unnormalised.
"""
from __future__ import annotations

import numpy as np

from shadergen.reference import dot, normalize, reference
from shadergen.reference.skin_common import _specular, beckmann, schlick


def ksk(n, l, v, rho_s, m, f0=0.028) -> np.ndarray:
    """GPU Gems 3 listing 14-2 (KS_Skin_Specular), the Beckmann term in closed form."""
    n_l = dot(n, l)
    h = l + v
    hn = normalize(h)
    fr = np.maximum(beckmann(dot(n, hn), m) * schlick(dot(hn, v), f0) / dot(h, h), 0.0)
    return np.where(n_l > 0, n_l * rho_s * fr, 0.0)


@reference("skin_ksk_specular")
def skin_ksk_specular(inputs: dict, params: dict) -> dict:
    return _specular(ksk, inputs, params)
