"""Helpers of the hair references (catalogue section 6, Drobot slides 73-77) that several of
them share: the strand frame (hair_kajiya_kay, hair_ward, hair_ward_pass) and Ward's lobe
(hair_ward, hair_ward_pass), written from the source:

- Ward, "Measuring and modeling anisotropic reflection", SIGGRAPH 1992, eq. 5: the
  anisotropic Gaussian f = rho_s / (4 pi ax ay sqrt(cos i cos r)) exp(-tan^2(d)
  (cos^2(phi)/ax^2 + sin^2(phi)/ay^2)), d the angle between H and N, phi the azimuth of H in
  the tangent frame (X, Y); radiance = f E cos i.

The references compute these from angles (arccos, arctan2, tan), not from the templates'
dot-product forms, so a slip in either shows up as a difference. Each technique's reference
is techniques/<name>/reference.py.
"""
from __future__ import annotations

import numpy as np

from . import dot, normalize


def _f64(a):
    return np.asarray(a, np.float64)


def strand_frame(normal, tangent, direction_map, params):
    """(N, X): unit normal and the strand direction per `direction` (0 geometry tangent made
    perpendicular to N, 1 that turned by the direction map's angle, 2 by uv_rotation)."""
    n = normalize(_f64(normal[..., :3]))
    t = _f64(tangent[..., :3])
    x = normalize(t - n * dot(n, t)[..., None])
    src = int(params["direction"])
    if src == 0:
        return n, x
    if src == 1:
        d = 2.0 * _f64(direction_map[..., :2]) - 1.0
        ang = np.arctan2(d[..., 1], d[..., 0])
    else:
        ang = np.full(n.shape[:-1], np.radians(params["uv_rotation"]))
    b = np.cross(n, x)
    return n, np.cos(ang)[..., None] * x + np.sin(ang)[..., None] * b


def ward(n, x, l, v, ax, ay):
    """Ward 1992 eq. 5 times cos i, per unit rho_s: from the half-angle d = angle(H, N) and
    the azimuth phi of H in (X, Y = N x X); 0 where cos i or cos r <= 0."""
    y = np.cross(n, x)
    h = normalize(l + v)
    ci, cr = dot(n, l), dot(n, v)
    d = np.arccos(np.clip(dot(h, n), -1.0, 1.0))
    phi = np.arctan2(dot(h, y), dot(h, x))
    with np.errstate(invalid="ignore", divide="ignore"):
        f = (np.exp(-np.tan(d) ** 2 * (np.cos(phi) ** 2 / ax ** 2 + np.sin(phi) ** 2 / ay ** 2))
             / (4 * np.pi * ax * ay * np.sqrt(ci * cr)))
    return np.where((ci > 0) & (cr > 0), f * ci, 0.0)
