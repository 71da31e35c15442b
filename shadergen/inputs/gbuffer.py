"""Generic procedural scenes that technique inputs name by `kind` (technique.toml [inputs]).

All arrays are (H, W, 4) float32 with row 0 = pixel y 0 = the bottom of the picture (the
runners upload them unflipped), computed analytically per pixel centre so that every kind of
one scene agrees at any size (an input at scale 0.25 is the same scene at a quarter of the
resolution). Random detail comes only from the `rng` make_inputs seeds per kind.

Scenes (world space: right-handed, y up, metres):

- G-buffer scene, seen from CAMERA looking along -z (vertical fov 40 deg): object 1, the
  "skin" sphere (centre 0, radius 1); object 2, a small sphere in front of its lower right
  (depth discontinuity across the overlap); object 0, a back wall z = -1.5.
  Kinds: scene_normal, scene_position, scene_tangent, scene_depth, scene_normal_depth,
  scene_object_id, scene_albedo, scene_thickness, back_buffer, light_buffer.
- Shadows: paraboloid_shadow_map, the dual-paraboloid depth map of the G-buffer scene from a
  point light at LIGHT_POS.
- Hair cards: hair_tangent, hair_alpha (24 cards across the picture).
- Water: the water scene's kinds (water_surface, water_bottom, water_depth, ...) are in
  water_scene.py.
- noise_rgba: white noise in [0, 1) (rotation textures for jittering).
"""
from __future__ import annotations

import numpy as np

from ..camera import Camera
from . import generator

CAMERA = np.array([0.0, 0.0, 5.0])       # matches skin_oily_blinn_phong's camera_pos default
LIGHT_POS = np.array([2.0, 3.0, 4.0])    # matches its light_pos default
FOV_Y = 40.0
NEAR, FAR = 0.1, 100.0                   # for the [0, 1] hyperbolic depth (D3D convention)
SHADOW_FAR = 20.0                        # paraboloid map depth = distance / SHADOW_FAR
SPHERES = [(1, np.array([0.0, 0.0, 0.0]), 1.0),       # (object id, centre, radius)
           (2, np.array([0.95, -0.55, 1.3]), 0.4)]
WALL_Z = -1.5
SKIN_ID = 1


def _rgba(*channels) -> np.ndarray:
    return np.stack(np.broadcast_arrays(*channels), -1).astype(np.float32)


def _normalize(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _camera_rays(w, h, eye, target, fov_y):
    """Unit ray directions through pixel centres; pixel y grows upward (row 0 = bottom): the
    camera of shadergen/camera.py (y up, no roll), fov_y in degrees."""
    return Camera(eye=tuple(eye), look_at=tuple(np.asarray(target, float)),
                  fov_y=np.radians(fov_y)).rays(w, h)


def _trace(origin, dirs):
    """Nearest hit of the G-buffer scene: (t, object id, normal)."""
    t = np.where(dirs[..., 2] < 0, (WALL_Z - origin[2]) / np.minimum(dirs[..., 2], -1e-12),
                 np.inf)
    ids = np.zeros(t.shape, int)
    for oid, c, r in SPHERES:
        oc = origin - c
        b = np.sum(dirs * oc, -1)
        disc = b * b - (np.sum(oc * oc) - r * r)
        ts = -b - np.sqrt(np.maximum(disc, 0.0))
        hit = (disc > 0) & (ts > 1e-6) & (ts < t)
        t, ids = np.where(hit, ts, t), np.where(hit, oid, ids)
    p = origin + t[..., None] * dirs
    n = np.broadcast_to(np.array([0.0, 0.0, 1.0]), p.shape).copy()
    for oid, c, r in SPHERES:
        n = np.where((ids == oid)[..., None], (p - c) / r, n)
    return t, ids, _normalize(n)


def _scene(w, h):
    d = _camera_rays(w, h, CAMERA, CAMERA - [0, 0, 1], FOV_Y)
    t, ids, n = _trace(CAMERA, d)
    p = CAMERA + t[..., None] * d
    return p, n, ids, t * -d[..., 2]          # linear view depth = distance along -z


def _tangent(n):
    """Unit tangent: along the spheres' parallels (cross(y, N)); +x on the wall and where
    that degenerates (the poles)."""
    t = np.cross([0.0, 1.0, 0.0], n)
    ln = np.linalg.norm(t, axis=-1, keepdims=True)
    return np.where(ln > 1e-6, t / np.maximum(ln, 1e-12), [1.0, 0.0, 0.0])


@generator("scene_normal")
def scene_normal(w, h, rng):
    """rgb = unit world normal, a = 1."""
    _, n, _, _ = _scene(w, h)
    return _rgba(n[..., 0], n[..., 1], n[..., 2], 1.0)


@generator("scene_position")
def scene_position(w, h, rng):
    """rgb = world position, a = 1."""
    p, _, _, _ = _scene(w, h)
    return _rgba(p[..., 0], p[..., 1], p[..., 2], 1.0)


@generator("scene_tangent")
def scene_tangent(w, h, rng):
    """rgb = unit tangent, perpendicular to scene_normal; a = bitangent sign (+1)."""
    _, n, _, _ = _scene(w, h)
    t = _tangent(n)
    return _rgba(t[..., 0], t[..., 1], t[..., 2], 1.0)


def _hyperbolic(z):
    return FAR / (FAR - NEAR) - FAR * NEAR / ((FAR - NEAR) * z)


@generator("scene_depth")
def scene_depth(w, h, rng):
    """r = linear view depth (m), g = object id, b = [0, 1] hyperbolic depth (near 0.1,
    far 100), a = 1. Depth jumps where the small sphere overlaps the big one and at the
    spheres' silhouettes against the wall."""
    _, _, ids, z = _scene(w, h)
    return _rgba(z, ids.astype(float), _hyperbolic(z), 1.0)


@generator("scene_normal_depth")
def scene_normal_depth(w, h, rng):
    """The talk's "light" G-buffer (slide 4, "Normal + Z"): rgb = unit normal, a = linear
    view depth."""
    _, n, _, z = _scene(w, h)
    return _rgba(n[..., 0], n[..., 1], n[..., 2], z)


@generator("scene_object_id")
def scene_object_id(w, h, rng):
    """r = object id (0 wall, 1 skin sphere, 2 small sphere), g = foreground mask (id > 0),
    b = skin mask (id == 1), a = 1."""
    _, _, ids, _ = _scene(w, h)
    return _rgba(ids.astype(float), (ids > 0).astype(float), (ids == SKIN_ID).astype(float), 1.0)


def _albedo(p, ids):
    """Per-object colours with high-frequency detail: fine checker and stripes."""
    base = np.array([[0.55, 0.5, 0.45], [0.8, 0.55, 0.45], [0.3, 0.45, 0.8]])[ids]
    checker = (np.floor(p[..., 0] * 12) + np.floor(p[..., 1] * 12)) % 2
    stripes = 0.5 + 0.5 * np.sin(40.0 * p[..., 0] + 25.0 * p[..., 1])
    return base * (0.7 + 0.2 * checker + 0.1 * stripes)[..., None]


@generator("scene_albedo")
def scene_albedo(w, h, rng):
    """rgb = albedo in [0, 1] with fine checker/stripe detail, a = 1."""
    p, _, ids, _ = _scene(w, h)
    a = _albedo(p, ids)
    return _rgba(a[..., 0], a[..., 1], a[..., 2], 1.0)


@generator("scene_thickness")
def scene_thickness(w, h, rng):
    """r = length of the view ray inside the object hit (sphere chord, m; 0 on the wall),
    g = that over the object's diameter, b = 0, a = 1."""
    d = _camera_rays(w, h, CAMERA, CAMERA - [0, 0, 1], FOV_Y)
    _, ids, _ = _trace(CAMERA, d)
    chord, rel = np.zeros(ids.shape), np.zeros(ids.shape)
    for oid, c, r in SPHERES:
        oc = CAMERA - c
        b = np.sum(d * oc, -1)
        disc = np.maximum(b * b - (np.sum(oc * oc) - r * r), 0.0)
        chord = np.where(ids == oid, 2 * np.sqrt(disc), chord)
        rel = np.where(ids == oid, np.sqrt(disc) / r, rel)
    return _rgba(chord, rel, 0.0, 1.0)


def _lighting(p, n):
    """Two lights: white at LIGHT_POS, blue-ish from the left; diffuse N.L and a Blinn
    specular luminance."""
    l1 = _normalize(LIGHT_POS - p)
    l2 = _normalize(np.array([-3.0, 1.0, 2.0]) - p)
    v = _normalize(CAMERA - p)
    diff = (np.maximum(np.sum(n * l1, -1), 0)[..., None] * [1.0, 0.95, 0.9]
            + np.maximum(np.sum(n * l2, -1), 0)[..., None] * [0.2, 0.3, 0.6])
    spec = np.maximum(np.sum(n * _normalize(l1 + v), -1), 0) ** 32
    return diff, spec


@generator("back_buffer")
def back_buffer(w, h, rng):
    """The lit scene before transparent surfaces: rgb = albedo x lighting with fine
    checker/stripe detail, per-pixel noise and an HDR highlight (rgb up to ~4), a = linear
    view depth ("handy to have depth information in alpha", slide 27)."""
    p, n, ids, z = _scene(w, h)
    diff, spec = _lighting(p, n)
    c = _albedo(p, ids) * (0.15 + diff) + 3.0 * spec[..., None]
    c = c * (1.0 + 0.05 * rng.uniform(-1, 1, c.shape))
    return _rgba(c[..., 0], c[..., 1], c[..., 2], z)


@generator("light_buffer")
def light_buffer(w, h, rng):
    """Light accumulation buffer: rgb = diffuse lighting (<= ~1.2), a = 8-bit specular
    luminance whose least significant bit is the skin mask (slide 63: "Mask encoded in one
    bit (LSB) of light buffer"). Alpha is an exact multiple of 1/255 so an unorm8 (or
    float16) input keeps the bit: decode with mod(round(a * 255.0), 2.0)."""
    p, n, ids, _ = _scene(w, h)
    diff, spec = _lighting(p, n)
    code = (np.round(np.clip(spec, 0, 1) * 255).astype(int) & ~1) | (ids == SKIN_ID)
    return _rgba(diff[..., 0], diff[..., 1], diff[..., 2], code / 255.0)


@generator("paraboloid_shadow_map")
def paraboloid_shadow_map(w, h, rng):
    """Dual-paraboloid shadow map of the G-buffer scene from a point light at LIGHT_POS
    (Brabec et al. 2002), both hemispheres in one texel: r = front (towards -z, the scene),
    g = back (+z), each distance / SHADOW_FAR; 1 outside the unit disc or where nothing is
    hit. Texel (u, v) in [0, 1]^2 maps to s = 2(u, v) - 1 and the direction
    d = (s.x, s.y, -(1 - |s|^2) / 2) / ((1 + |s|^2) / 2) for the front (z negated for back),
    i.e. s = d.xy / (1 + |d.z|)."""
    u = (np.arange(w) + 0.5) / w * 2 - 1
    v = (np.arange(h) + 0.5) / h * 2 - 1
    sx, sy = np.meshgrid(u, v)
    r2 = sx * sx + sy * sy
    out = []
    for sign in (-1.0, 1.0):
        d = _normalize(np.stack([2 * sx, 2 * sy, sign * (1 - r2)], -1))
        t, _, _ = _trace(LIGHT_POS, d)
        depth = np.where((r2 <= 1) & np.isfinite(t), np.minimum(t / SHADOW_FAR, 1.0), 1.0)
        out.append(depth)
    return _rgba(out[0], out[1], 0.0, 1.0)


HAIR_CARDS = 24


@generator("hair_tangent")
def hair_tangent(w, h, rng):
    """Hair cards across the picture, strands flowing downward with a per-card wave:
    rgb = unit tangent (root to tip, mostly -y), a = per-card shift in [-0.5, 0.5] (the
    Kajiya-Kay tangent shift of slide 75) plus fine per-strand noise."""
    x = (np.arange(w) + 0.5) / w
    y = (np.arange(h) + 0.5) / h
    xx, yy = np.meshgrid(x, y)
    card = np.minimum((xx * HAIR_CARDS).astype(int), HAIR_CARDS - 1)
    phase = rng.uniform(0, 2 * np.pi, HAIR_CARDS)[card]
    shift = rng.uniform(-0.4, 0.4, HAIR_CARDS)[card] + 0.1 * rng.uniform(-1, 1, xx.shape)
    t = _normalize(np.stack([0.4 * np.sin(6 * yy + phase), -np.ones_like(xx),
                             0.3 * np.cos(4 * yy + phase)], -1))
    return _rgba(t[..., 0], t[..., 1], t[..., 2], shift)


@generator("hair_alpha")
def hair_alpha(w, h, rng):
    """r = coverage in [0, 1] (strand profile across each card, thinning towards the tips),
    g = card index / 24, b = 0, a = 1."""
    x = (np.arange(w) + 0.5) / w
    y = (np.arange(h) + 0.5) / h
    xx, yy = np.meshgrid(x, y)
    f = xx * HAIR_CARDS
    profile = np.sqrt(np.clip(1 - np.abs(2 * (f - np.floor(f)) - 1), 0, 1))
    length = rng.uniform(0.2, 0.5, HAIR_CARDS)[np.minimum(f.astype(int), HAIR_CARDS - 1)]
    cov = profile * np.clip((yy - length) / 0.3, 0, 1)
    return _rgba(cov, np.floor(f) / HAIR_CARDS, 0.0, 1.0)


@generator("noise_rgba")
def noise_rgba(w, h, rng):
    """Independent uniform noise in [0, 1) per channel (per-pixel rotation for jittering)."""
    return rng.uniform(0.0, 1.0, (h, w, 4)).astype(np.float32)
