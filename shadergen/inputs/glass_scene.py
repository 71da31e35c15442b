"""Procedural inputs of the fully transparent surfaces (Drobot, seed slides 27-31): the scene
every glass and translucency technique reads (refraction_masked, reflection_spheremap,
reflection_dual_paraboloid, glass_fresnel, pyramid_downsample, translucency_lerp); the pyramid
levels (backbuffer_pyramid.py) and translucency_lerp's map are made from it too.

One small view-space scene, rendered analytically at any size: a camera at the origin looking
down -z (vertical half-angle tan = 0.5, square pixels), an opaque background plane at depth 6
with a smooth pattern, an opaque red bar at depth 2 (a *foreground* object the refraction must
not pull in), and a glass sphere (centre (0, 0, -4), radius 1.3) between them.

- ``glass_backbuffer``: what the opaque pass left: rgb = colour, a = linear view depth (-z, m),
  "handy to have depth information in alpha" (slide 27). Declared float16, as an HDR buffer.
- ``glass_normal``: the glass surface's view-space normal, a = coverage (1 where the sphere is
  visible, 0 elsewhere and where the bar hides it).
- ``glass_position``: the glass surface's view-space position (the background's where none).

The sky's dual-paraboloid environment map (``glass_env_front`` / ``glass_env_back``), read by
reflection_dual_paraboloid only, is techniques/reflection_dual_paraboloid/inputs.py.
"""
from __future__ import annotations

import numpy as np

from . import generator, rgba

TAN_HALF_FOV_Y = 0.5          # proj = (1 / (tan * aspect), 1 / tan) = (2 h / w, 2)
BACKGROUND_DEPTH = 6.0
BAR_DEPTH, BAR_X = 2.0, (0.2, 0.5)
SPHERE_CENTRE, SPHERE_RADIUS = np.array([0.0, 0.0, -4.0]), 1.3


def camera_rays(w: int, h: int) -> np.ndarray:
    """(h, w, 3) view-space ray directions through pixel centres, z = -1 (not normalized)."""
    tx = TAN_HALF_FOV_Y * w / h
    x = ((np.arange(w) + 0.5) / w * 2.0 - 1.0) * tx
    y = ((np.arange(h) + 0.5) / h * 2.0 - 1.0) * TAN_HALF_FOV_Y
    xx, yy = np.meshgrid(x, y)
    return np.stack([xx, yy, -np.ones_like(xx)], -1)


def background_colour(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """A soft checker (period 0.5 m) between warm and cool, over a vertical gradient: smooth, so
    bilinear sampling stays well conditioned, with enough structure to see distortion."""
    k = 0.5 + 0.5 * np.sin(4.0 * np.pi * x) * np.sin(4.0 * np.pi * y)
    warm = np.array([0.95, 0.78, 0.36])
    cool = np.array([0.12, 0.26, 0.52])
    rgb = warm * k[..., None] + cool * (1.0 - k[..., None])
    return rgb * (0.8 + 0.05 * y)[..., None]


def scene(w: int, h: int) -> dict[str, np.ndarray]:
    """Every buffer of the scene at (w, h), float64."""
    d = camera_rays(w, h)
    # Opaque pass: background plane, then the bar in front of it.
    rgb = background_colour(d[..., 0] * BACKGROUND_DEPTH, d[..., 1] * BACKGROUND_DEPTH)
    depth = np.full(d.shape[:2], BACKGROUND_DEPTH)
    bx = d[..., 0] * BAR_DEPTH
    bar = (bx >= BAR_X[0]) & (bx <= BAR_X[1])
    bar_rgb = np.stack([0.85 + 0.05 * d[..., 1], np.full_like(bx, 0.08), np.full_like(bx, 0.06)], -1)
    rgb = np.where(bar[..., None], bar_rgb, rgb)
    depth = np.where(bar, BAR_DEPTH, depth)
    # Glass sphere: nearest ray hit |t d - C| = r.
    a = np.sum(d * d, -1)
    b = -2.0 * (d @ SPHERE_CENTRE)
    c = SPHERE_CENTRE @ SPHERE_CENTRE - SPHERE_RADIUS ** 2
    disc = b * b - 4.0 * a * c
    hit = disc > 0.0
    t = (-b - np.sqrt(np.where(hit, disc, 0.0))) / (2.0 * a)
    p_sphere = t[..., None] * d
    n_sphere = (p_sphere - SPHERE_CENTRE) / SPHERE_RADIUS
    coverage = hit & ~bar                      # the bar (depth 2) is nearer than the sphere
    p_bg = d * BACKGROUND_DEPTH
    position = np.where(hit[..., None], p_sphere, p_bg)
    normal = np.where(coverage[..., None], n_sphere, np.array([0.0, 0.0, 1.0]))
    return {"rgb": rgb, "depth": depth, "normal": normal, "position": position,
            "coverage": coverage.astype(np.float64), "bar": bar}



@generator("glass_backbuffer")
def glass_backbuffer(w, h, rng):
    s = scene(w, h)
    return rgba(s["rgb"], s["depth"])


@generator("glass_normal")
def glass_normal(w, h, rng):
    s = scene(w, h)
    return rgba(s["normal"], s["coverage"])


@generator("glass_position")
def glass_position(w, h, rng):
    s = scene(w, h)
    return rgba(s["position"], 1.0)
