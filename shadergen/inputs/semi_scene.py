"""The scene several semi-transparent techniques read (TECHNIQUES.md section 4, slides 32-46).

One small opaque scene (a tilted back plane, a sphere, a slab; object ids 0, 1, 2) and up to
three transparent sheets in front of it. Every field is a function of normalized screen
position, so the same kind generated at scale 0.5 is the scene rendered at quarter resolution
(the low-res buffers of the bilateral upscale), not a filtered copy of the full-res one.

The pure field functions (``scene``, ``sheet_light`` ...) are public: the benchmark and the
docs build the full-resolution ground truth and pattern-interleaved buffers from them. The
kinds registered here are those several techniques read (the sheets' materials, normal and
specular); a kind only one technique reads is in its folder (techniques/semi_*/inputs.py).
"""
from __future__ import annotations

import numpy as np

from ..tables.semi import LAYER_PATTERNS
from . import generator, rgba

LIGHT_DIR = np.array([0.45, 0.55, 0.70]) / np.linalg.norm([0.45, 0.55, 0.70])
HALF_VEC = (LIGHT_DIR + [0.0, 0.0, 1.0]) / np.linalg.norm(LIGHT_DIR + [0.0, 0.0, 1.0])

def coords(w: int, h: int):
    """Pixel-centre coordinates: x in [-1, 1], y scaled by the aspect (square pixels)."""
    x = (np.arange(w) + 0.5) / w * 2.0 - 1.0
    y = ((np.arange(h) + 0.5) / h * 2.0 - 1.0) * (h / w)
    return np.meshgrid(x, y)


def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def scene(w: int, h: int) -> dict[str, np.ndarray]:
    """The opaque scene: normal (h,w,3), view depth (h,w), object id (h,w), albedo (h,w,3),
    lighting at albedo 1 (h,w,3) and shaded colour = albedo * lighting (h,w,3)."""
    x, y = coords(w, h)
    # id 0: back plane, depth 6 + 0.8 x (tilted), normal from the depth gradient.
    depth = 6.0 + 0.8 * x
    normal = np.broadcast_to(_unit(np.array([-0.3, 0.0, 1.0])), x.shape + (3,)).copy()
    oid = np.zeros_like(x)
    albedo = np.stack([0.55 + 0.25 * np.sin(13.0 * x + 3.0 * y), 0.5 + 0.0 * x,
                       0.45 + 0.2 * np.cos(11.0 * y)], -1)
    # id 2: slab x in [0.05, 0.9], y in [-0.75, 0.55], plane z = 4 + 0.9 y.
    slab = (x > 0.05) & (x < 0.9) & (y > -0.75) & (y < 0.55)
    z_slab = 4.0 + 0.9 * y
    # id 1: sphere centre (-0.3, 0.05), radius 0.55, front at depth 3 - sqrt(r^2 - d^2) * 1.2.
    d2 = (x + 0.3) ** 2 + (y - 0.05) ** 2
    ball = d2 < 0.55 ** 2
    zc = np.sqrt(np.clip(0.55 ** 2 - d2, 0.0, None)) / 0.55
    z_ball = 3.0 - 0.66 * zc
    for mask, z, n, i, a in (
            (slab, z_slab, _unit(np.array([0.0, -0.67, 1.0])), 2.0,
             np.stack([0.2 + 0.1 * x, 0.35 + 0.1 * y, 0.75 + 0.0 * x], -1)),
            (ball, z_ball, None, 1.0,
             np.stack([0.8 + 0.0 * x, 0.3 + 0.1 * np.sin(20.0 * y), 0.2 + 0.0 * x], -1))):
        front = mask & (z < depth)
        depth = np.where(front, z, depth)
        if n is None:
            n = _unit(np.stack([(x + 0.3) / 0.55, (y - 0.05) / 0.55, zc + 1e-6], -1))
        normal = np.where(front[..., None], n, normal)
        oid = np.where(front, i, oid)
        albedo = np.where(front[..., None], a, albedo)
    n_l = np.clip(np.sum(normal * LIGHT_DIR, -1), 0.0, None)
    n_h = np.clip(np.sum(normal * HALF_VEC, -1), 0.0, None)
    light = (0.15 + n_l + 0.5 * n_h ** 24)[..., None] * np.ones(3)
    return {"normal": normal, "depth": depth, "id": oid, "albedo": albedo, "light": light,
            "color": albedo * light}


# Transparent sheets, back to front: wave normal parameters, coverage ellipse, tint, alpha.
SHEETS = {
    1: dict(wave=(5.0, 4.0, 1.0), ellipse=(0.0, 0.0, 0.8, 0.65), tint=(0.6, 0.85, 1.0), alpha=0.55),
    2: dict(wave=(7.0, 3.0, 2.0), ellipse=(-0.35, -0.2, 0.55, 0.5), tint=(1.0, 0.8, 0.4), alpha=0.45),
    3: dict(wave=(3.0, 8.0, 0.5), ellipse=(0.4, 0.25, 0.5, 0.45), tint=(0.7, 1.0, 0.6), alpha=0.4),
}


def sheet_normal(w: int, h: int, k: int = 1) -> np.ndarray:
    x, y = coords(w, h)
    fx, fy, ph = SHEETS[k]["wave"]
    return _unit(np.stack([-0.35 * np.sin(fx * x + ph), -0.3 * np.cos(fy * y + ph),
                           np.ones_like(x)], -1))


def sheet_coverage(w: int, h: int, k: int = 1) -> np.ndarray:
    x, y = coords(w, h)
    cx, cy, rx, ry = SHEETS[k]["ellipse"]
    return (((x - cx) / rx) ** 2 + ((y - cy) / ry) ** 2 < 1.0).astype(np.float64)


def sheet_light(w: int, h: int, k: int = 1) -> np.ndarray:
    """Lighting of sheet k at albedo 1 (what the light buffer holds at its pixels)."""
    n = sheet_normal(w, h, k)
    n_l = np.clip(np.sum(n * LIGHT_DIR, -1), 0.0, None)
    n_h = np.clip(np.sum(n * HALF_VEC, -1), 0.0, None)
    return (0.1 + n_l + 0.6 * n_h ** 32)[..., None] * np.ones(3)


def sheet_material(w: int, h: int, k: int = 1) -> np.ndarray:
    """rgb = the sheet's full-resolution albedo texture, a = alpha (0 outside the sheet)."""
    x, y = coords(w, h)
    s = SHEETS[k]
    stripes = 0.8 + 0.2 * np.sin(17.0 * (x + 0.5 * y))
    rgb = np.asarray(s["tint"]) * stripes[..., None]
    a = s["alpha"] * (0.85 + 0.15 * np.cos(6.0 * x)) * sheet_coverage(w, h, k)
    return np.concatenate([rgb, a[..., None]], -1)


def checker_accum(light: np.ndarray, background: np.ndarray, phase: int = 1) -> np.ndarray:
    """Slide 39's accumulation buffer: pixels with (x + y) & 1 == phase hold the transparent
    surface's lighting, the others the shaded background. (h,w,3) each -> (h,w,3)."""
    h, w = light.shape[:2]
    yy, xx = np.mgrid[0:h, 0:w]
    own = ((xx + yy) & 1) == phase
    return np.where(own[..., None], light, background)


def by_quad(fields: list[np.ndarray]) -> np.ndarray:
    """Interleave four (h,w,c) fields: pixel (x, y) takes fields[(x & 1) + 2 * (y & 1)]."""
    h, w = fields[0].shape[:2]
    yy, xx = np.mgrid[0:h, 0:w]
    q = (xx & 1) + 2 * (yy & 1)
    return np.choose(q[..., None], fields)


def layered_accum(pattern: int, lights: list[np.ndarray]) -> np.ndarray:
    """The light buffer after shading the 2x2-pattern G-buffer: each pixel holds the lighting
    of the layer its quad position belongs to. lights[k]: (h,w,3) lighting of layer k."""
    return by_quad([lights[k] for k in LAYER_PATTERNS[pattern][1]])


# -- registered kinds -----------------------------------------------------------------------
def _sheet_material_kind(k):
    return lambda w, h, rng: sheet_material(w, h, k).astype(np.float32)


for _k in (1, 2, 3):
    generator(f"semi_sheet{_k}_material")(_sheet_material_kind(_k))


@generator("semi_sheet_normal")
def _sheet_normal(w, h, rng):
    """xyz = sheet 1's unit normal, w = its coverage (1 inside, 0 outside)."""
    return rgba(sheet_normal(w, h, 1), sheet_coverage(w, h, 1))


@generator("semi_sheet_specular")
def _sheet_specular(w, h, rng):
    """r = specular intensity, g = gloss, with per-pixel noise (stored unorm8)."""
    x, y = coords(w, h)
    spec = 0.6 + 0.2 * np.sin(5.0 * x) + 0.05 * rng.uniform(-1, 1, x.shape)
    gloss = 0.7 + 0.2 * np.cos(4.0 * y) + 0.05 * rng.uniform(-1, 1, x.shape)
    return rgba(np.stack([spec, gloss, np.zeros_like(x)], -1))
