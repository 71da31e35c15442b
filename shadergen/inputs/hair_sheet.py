"""The hair scene (catalogue section 6, seed slides 73-77) the hair techniques share: a
G-buffer of hair cards (hair_normal, hair_position), a direction map (hair_direction), and the
sheet and Blinn-Phong lighting that hair_ward_pass's back buffer and hair_smart_blur's dithered
frame (their techniques/<name>/inputs.py) are made of.

The scene: the camera of inputs/gbuffer.py (at (0, 0, 5), fov 40 deg) looks at a gently domed
sheet of hair, z = 0.6 - 0.1 x^2 - 0.05 y^2 (metres), cut into HAIR_CARDS cards across the
picture like gbuffer's hair_tangent / hair_alpha; each card is rounded (its normal turns by
up to ~31 deg across the card, so highlights band per card). Hair covers the sheet above a
wavy line (y > -1.1 + 0.25 sin 3x); below it is skin. The strand tangents are gbuffer's
`hair_tangent` (reused by name); they are not perpendicular to these normals, which the
techniques handle (Gram-Schmidt). Everything is analytic: no random numbers.
"""
from __future__ import annotations

import numpy as np

from . import generator, rgba
from .gbuffer import CAMERA, FOV_Y, HAIR_CARDS, _camera_rays, _normalize

# The deferred pass's two lights (hair_ward_pass's defaults): positions (m) and colours.
LIGHTS = ((np.array([2.0, 3.0, 4.0]), np.array([1.0, 0.95, 0.9])),
          (np.array([-3.0, 1.0, 2.0]), np.array([0.2, 0.3, 0.6])))
HAIR_ALBEDO = np.array([0.35, 0.22, 0.12])
SKIN_ALBEDO = np.array([0.8, 0.55, 0.45])


def _sheet(w, h):
    """Hit point, unit normal (card roundness included), hair mask, linear depth, card
    fraction f in [0, 1) across the card."""
    d = _camera_rays(w, h, CAMERA, CAMERA - [0, 0, 1], FOV_Y)
    # CAMERA + t d on z = 0.6 - 0.1 x^2 - 0.05 y^2: a t^2 + b t + c = 0, nearest root in the
    # stable form; a grazing miss (wide pictures) clamps to the tangent point.
    a = 0.1 * d[..., 0] ** 2 + 0.05 * d[..., 1] ** 2
    b, c = d[..., 2], CAMERA[2] - 0.6
    t = 2 * c / (-b + np.sqrt(np.maximum(b * b - 4 * a * c, 0.0)))
    p = CAMERA + t[..., None] * d
    n = _normalize(np.stack([0.2 * p[..., 0], 0.1 * p[..., 1], np.ones_like(t)], -1))
    u = (np.arange(w) + 0.5) / w
    f = np.broadcast_to(u * HAIR_CARDS - np.floor(u * HAIR_CARDS), t.shape)
    n = _normalize(n + (0.6 * (2 * f - 1))[..., None] * [1.0, 0.0, 0.0])
    mask = p[..., 1] > -1.1 + 0.25 * np.sin(3 * p[..., 0])
    return p, n, mask, t * -d[..., 2], f


@generator("hair_normal")
def hair_normal(w, h, rng):
    """rgb = unit world normal of the hair cards (skin below the hair line), a = hair mask."""
    _, n, mask, _, _ = _sheet(w, h)
    return rgba(n, mask.astype(float))


@generator("hair_position")
def hair_position(w, h, rng):
    """rgb = world position (m), a = 1."""
    p, _, _, _, _ = _sheet(w, h)
    return rgba(p)


@generator("hair_direction")
def hair_direction(w, h, rng):
    """Direction map (slide 75: "direction texture map"): rg = 0.5 + 0.5 (cos a, sin a), the
    strand direction in the tangent frame (T, N x T), a smooth flow a = 0.5 sin(3u + 2v) rad;
    b = 0, alpha = 1. Stored 8-bit; the shader renormalizes."""
    u = (np.arange(w) + 0.5) / w
    v = (np.arange(h) + 0.5) / h
    uu, vv = np.meshgrid(u, v)
    ang = 0.5 * np.sin(3 * uu + 2 * vv)
    return rgba(np.stack([0.5 + 0.5 * np.cos(ang), 0.5 + 0.5 * np.sin(ang),
                          np.zeros_like(ang)], -1))


def blinn_phong(p, n, albedo):
    """What the deferred pass leaves in the back buffer (slide 76: "Backbuffer contains
    Blinn-Phong lit hair"): albedo (0.1 + sum N.L c) + 0.2 sum (N.H)^32 c over LIGHTS."""
    v = _normalize(CAMERA - p)
    c = 0.1 * albedo
    for pos, col in LIGHTS:
        l = _normalize(pos - p)
        hv = _normalize(l + v)
        nl = np.maximum(np.sum(n * l, -1), 0.0)[..., None]
        c = c + albedo * nl * col + 0.2 * (np.maximum(np.sum(n * hv, -1), 0.0) ** 32)[..., None] * col
    return c
