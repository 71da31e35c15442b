"""Optics every transparent-surface reference uses (glass, water): reflection, Snell's law in
vector form, Schlick's Fresnel from an index of refraction. float64, from the formulas.
"""
from __future__ import annotations

import numpy as np

from . import dot


def reflect(i: np.ndarray, n: np.ndarray) -> np.ndarray:
    return i - 2.0 * dot(n, i)[..., None] * n


def refract(i: np.ndarray, n: np.ndarray, eta: float) -> np.ndarray:
    c = -dot(n, i)
    k = 1.0 - eta * eta * (1.0 - c * c)
    t = eta * i + (eta * c - np.sqrt(np.maximum(k, 0.0)))[..., None] * n
    return np.where((k < 0.0)[..., None], 0.0, t)


def schlick(cos_theta: np.ndarray, ior: float) -> np.ndarray:
    """Schlick 1994: F0 + (1 - F0)(1 - cos)^5, F0 = ((n - 1) / (n + 1))^2."""
    f0 = ((ior - 1.0) / (ior + 1.0)) ** 2
    return f0 + (1.0 - f0) * (1.0 - cos_theta) ** 5
