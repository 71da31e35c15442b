"""The water scene several water techniques read (catalogue section 7, seed slides 78-111).

A plane y = 0 over a bottom 1 m deep that slopes up to the right, with a curved shoreline,
seen from WATER_CAMERA (world space: right-handed, y up, metres; arrays as the G-buffer
scenes of gbuffer.py: (H, W, 4) float32, row 0 = the bottom of the picture):

- water_surface, water_bottom, water_depth: the geometry along the view rays (traced once per
  size: six water inputs read the same rays).
- water_backbuffer (the opaque pass: lit sand and grass, depth in alpha),
  water_backbuffer_blur (its 4x4-supersampled mean, for a quarter-size Tyndall buffer),
  water_normal (small surface waves: normal, height in alpha).
- water_reflection_rgbm: the planar reflection buffer (slide 86: low res, "must be HDR": a sky
  gradient, a sun glow up to ~7.5, dark shore silhouettes, fine noise) as the RGBM8 encode
  pass leaves it (range 8, shadergen/codecs.py; declare it unorm8 so every backend and the
  reference read the 8-bit codes). Its HDR form before encoding is water_rgbm_encode's input
  (techniques/water_rgbm_encode/inputs.py).

The inputs of one water technique alone are in its folder: water_grid
(techniques/water_gerstner/inputs.py), water_foam (water_surface), water_swamp_blur
(water_swamp), water_reflection_hdr (water_rgbm_encode).
"""
from __future__ import annotations

import functools

import numpy as np

from ..codecs import rgbm_encode     # the RGBM8 storage encoding, shadergen/codecs.py
from . import generator, rgba
from .gbuffer import _camera_rays, _rgba

WATER_CAMERA = (np.array([0.0, 3.0, 4.0]), np.array([0.0, 0.0, -1.0]))  # eye, target
WATER_FOV_Y = 45.0
WATER_MAX_T = 40.0                       # a view ray that meets no bottom stops here
RGBM_RANGE = 8.0           # water_rgbm_decode's default range


def _bottom_y(x, z):
    """Sea bottom: flat at 1 m deep, sloping up to the right; the shoreline (y = 0) curves
    around x ~ 1."""
    return np.maximum(0.25 * x - 0.25 + 0.1 * np.sin(1.9 * z), -1.0)


@functools.lru_cache(maxsize=2)   # six water inputs trace the same rays
def _water(w, h):
    eye, target = WATER_CAMERA
    d = _camera_rays(w, h, eye, target, WATER_FOV_Y)
    ts = -eye[1] / np.minimum(d[..., 1], -1e-9)                  # water plane y = 0
    # bottom: first sign change of the height above it along the ray, then bisection (a
    # fixed number of steps: deterministic, and no Newton divergence at grazing rays)
    def above(t):
        p = eye + t[..., None] * d
        return p[..., 1] - _bottom_y(p[..., 0], p[..., 2])
    steps = np.linspace(0.0, WATER_MAX_T, 97)
    lo, hi = np.zeros(ts.shape), np.full(ts.shape, WATER_MAX_T)
    found = np.zeros(ts.shape, bool)
    for a, b in zip(steps[:-1], steps[1:]):
        cross = ~found & (above(np.full(ts.shape, b)) <= 0)
        lo, hi, found = np.where(cross, a, lo), np.where(cross, b, hi), found | cross
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        under = above(mid) <= 0
        lo, hi = np.where(under, lo, mid), np.where(under, mid, hi)
    tb = np.where(found, 0.5 * (lo + hi), WATER_MAX_T)
    water = tb > ts                                               # land in front: no water
    return eye, d, np.where(water, ts, tb), tb, water


@generator("water_surface")
def water_surface(w, h, rng):
    """rgb = world position of the first surface the view ray meets (water plane y = 0, or
    the land above the shoreline), a = water mask (1 water, 0 land)."""
    eye, d, ts, _, water = _water(w, h)
    p = eye + ts[..., None] * d
    return _rgba(p[..., 0], p[..., 1], p[..., 2], water.astype(float))


@generator("water_bottom")
def water_bottom(w, h, rng):
    """rgb = world position of the bottom (or land) behind the water along the view ray,
    a = its linear view depth."""
    eye, d, _, tb, _ = _water(w, h)
    p = eye + tb[..., None] * d
    fwd = WATER_CAMERA[1] - eye
    z = tb * np.sum(d * fwd / np.linalg.norm(fwd), -1)
    return _rgba(p[..., 0], p[..., 1], p[..., 2], z)


@generator("water_depth")
def water_depth(w, h, rng):
    """r = linear view depth of the first surface (water or land), g = of the bottom behind
    it, b = vertical water depth below the surface point (0 on land; shore fade-out),
    a = length of the view ray through the water (0 on land; extinction, slides 88-90)."""
    eye, d, ts, tb, water = _water(w, h)
    fwd = WATER_CAMERA[1] - eye
    cosf = np.sum(d * fwd / np.linalg.norm(fwd), -1)
    ps = eye + ts[..., None] * d
    depth = np.where(water, -_bottom_y(ps[..., 0], ps[..., 2]), 0.0)
    return _rgba(ts * cosf, tb * cosf, np.maximum(depth, 0.0), np.where(water, tb - ts, 0.0))


# -- the planar reflection buffer ---------------------------------------------------------
def _centres(w: int, h: int):
    u = (np.arange(w) + 0.5) / w
    v = (np.arange(h) + 0.5) / h
    return np.meshgrid(u, v)


def _reflection(w, h, rng):
    u, v = _centres(w, h)
    sky = np.stack([0.25 + 0.9 * (1 - v) ** 3, 0.45 + 0.8 * (1 - v) ** 3, 0.9 + 0.5 * (1 - v)], -1)
    r2 = ((u - 0.7) * 2.0) ** 2 + ((v - 0.35) * 3.0) ** 2
    sun = 7.0 * np.exp(-r2 / 0.004) + 0.8 * np.exp(-r2 / 0.05)
    c = sky + sun[..., None] * [1.0, 0.9, 0.7]
    hills = v < 0.18 + 0.06 * np.sin(9.0 * u) + 0.03 * np.sin(31.0 * u)
    c = np.where(hills[..., None], [0.03, 0.06, 0.02], c)
    return c * (1.0 + 0.04 * rng.uniform(-1, 1, c.shape))


@generator("water_reflection_rgbm")
def water_reflection_rgbm(w, h, rng):
    """RGBM encoding (range 8) of a reflection like water_reflection_hdr's, as the encode
    pass writes it before the RGBA8 target rounds it to k/255."""
    hdr = _reflection(w, h, rng).astype(np.float16).astype(np.float64)
    return rgbm_encode(hdr, RGBM_RANGE).astype(np.float32)


# -- the camera view of the water scene -----------------------------------------------------


def _bottom_colour(p: np.ndarray, rng) -> np.ndarray:
    """Lit sand below the water, grass above it: rippled stripes and a fine checker (detail
    the refraction visibly moves), per-pixel noise; HDR-free (<= ~1)."""
    x, y, z = p[..., 0], p[..., 1], p[..., 2]
    sand = np.array([0.76, 0.66, 0.45])
    grass = np.array([0.22, 0.42, 0.12])
    land = np.clip(y * 8.0, 0.0, 1.0)[..., None]
    base = sand * (1 - land) + grass * land
    ripples = 0.5 + 0.5 * np.sin(9.0 * x + 2.0 * np.sin(1.3 * z))
    checker = (np.floor(x * 2.0) + np.floor(z * 2.0)) % 2
    c = base * (0.55 + 0.25 * ripples + 0.15 * checker)[..., None]
    return c * (1.0 + 0.04 * rng.uniform(-1, 1, c.shape))


@generator("water_backbuffer")
def water_backbuffer(w, h, rng):
    """The opaque pass under and around the water (what the water pass refracts): rgb = lit
    bottom and shore, a = linear view depth (as water_bottom's)."""
    b = water_bottom(w, h, rng).astype(np.float64)
    return rgba(_bottom_colour(b[..., :3], rng), b[..., 3])


@generator("water_backbuffer_blur")
def water_backbuffer_blur(w, h, rng):
    """The back buffer blurred (Tyndall scattering, slide 89; declare it at a lower scale):
    each texel is the mean of a 4x4 supersampled water_backbuffer."""
    s = 4
    hi = water_backbuffer(w * s, h * s, rng).astype(np.float64)
    return hi.reshape(h, s, w, s, 4).mean(axis=(1, 3)).astype(np.float32)


WAVES = [(0.05, (1.3, 0.4), 0.3), (0.03, (-0.5, 2.1), 1.1), (0.015, (3.1, -2.3), 2.0)]


def wave_height(x, z):
    """Small surface waves on the water plane (m): sum a sin(k.(x, z) + phase)."""
    return sum(a * np.sin(k[0] * x + k[1] * z + ph) for a, k, ph in WAVES)


@generator("water_normal")
def water_normal(w, h, rng):
    """rgb = world-space unit normal of the water surface (the per-pixel normal the water
    pass reads; slopes <= ~0.15), a = wave height above the still surface (m); land: (0, 1, 0)
    and 0."""
    s = water_surface(w, h, rng).astype(np.float64)
    x, z, water = s[..., 0], s[..., 2], s[..., 3] > 0
    dx = sum(a * k[0] * np.cos(k[0] * x + k[1] * z + ph) for a, k, ph in WAVES)
    dz = sum(a * k[1] * np.cos(k[0] * x + k[1] * z + ph) for a, k, ph in WAVES)
    n = np.stack([-dx, np.ones_like(x), -dz], -1)
    n = n / np.linalg.norm(n, axis=-1, keepdims=True)
    n = np.where(water[..., None], n, [0.0, 1.0, 0.0])
    return rgba(n, np.where(water, wave_height(x, z), 0.0))
