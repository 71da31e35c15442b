"""Skin references beyond the two-lobe Blinn-Phong (Drobot slides 49-72), numpy float64,
written from the formulas of the cited sources, never from the templates:

- Kelemen & Szirmay-Kalos 2001 as GPU Gems 3 ch. 14 (d'Eon & Luebke, listing 14-2) writes it:
  PHBeckmann(c, m) = exp(-tan^2(acos c) / m^2) / (m^2 c^4), Schlick F with F0 = 0.028,
  spec = N.L rho_s max(PH F / dot(h, h), 0), h = L + V unnormalised.
- Cook & Torrance 1982: R = F D G / (pi (N.L)(N.V)), D the Beckmann distribution as above,
  G = min(1, 2 (N.H)(N.V) / (V.H), 2 (N.H)(N.L) / (V.H)); Schlick 1994 for F.
- Screen-space SSS (slides 61-63) with the six-Gaussian profile of GPU Gems 3 ch. 14
  (Table 14-1), G(v, r) = exp(-r^2 / 2v) / (2 pi v); the 9-tap quadrature the technique
  declares (techniques/skin_sss_screen/technique.toml summary).
- Backside translucency (slides 70-71; Green 2004, GPU Gems ch. 16): max(-N.L, 0)
  exp(-sigma t), t from a thickness map or from the light's shadow depth map.
"""
from __future__ import annotations

import numpy as np

from ..tables.jitter import alternating_table
from ..tables.skin import SKIN_PROFILE
from . import dot, normalize, reference, rgba
from .pixels import pattern_index, pixel_grid


def _vec(params: dict, name: str) -> np.ndarray:
    return np.asarray(params[name], np.float64)


def _surface(inputs: dict, params: dict):
    n = normalize(inputs["normal"][..., :3].astype(np.float64))
    p = inputs["position"][..., :3].astype(np.float64)
    return n, p


def _rho_m(inputs: dict, params: dict):
    if params["use_map"]:
        rmap = inputs["region_map"].astype(np.float64)
        return rmap[..., 0], rmap[..., 1]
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


def ksk(n, l, v, rho_s, m, f0=0.028) -> np.ndarray:
    """GPU Gems 3 listing 14-2 (KS_Skin_Specular), the Beckmann term in closed form."""
    n_l = dot(n, l)
    h = l + v
    hn = normalize(h)
    fr = np.maximum(beckmann(dot(n, hn), m) * schlick(dot(hn, v), f0) / dot(h, h), 0.0)
    return np.where(n_l > 0, n_l * rho_s * fr, 0.0)


def cook_torrance(n, l, v, rho_s, m, f0=0.028) -> np.ndarray:
    """rho_s R(L, V) N.L with R = F D G / (pi (N.L)(N.V)) (Cook & Torrance 1982)."""
    n_l, n_v = dot(n, l), dot(n, v)
    h = normalize(l + v)
    n_h, v_h = dot(n, h), dot(v, h)
    g = np.minimum(1.0, np.minimum(2 * n_h * n_v / v_h, 2 * n_h * n_l / v_h))
    ok = (n_l > 0) & (n_v > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = schlick(v_h, f0) * beckmann(n_h, m) * g / (np.pi * n_l * n_v)
    return np.where(ok, rho_s * r * n_l, 0.0)


def _specular(fn, inputs: dict, params: dict) -> dict:
    n, p = _surface(inputs, params)
    v = normalize(_vec(params, "camera_pos") - p)
    l = normalize(_vec(params, "light_pos") - p)
    rho, m = _rho_m(inputs, params)
    s = fn(n, l, v, rho, m, params["f0"])
    return {"specular": rgba(s[..., None] * _vec(params, "light_color"))}


@reference("skin_ksk_specular")
def skin_ksk_specular(inputs: dict, params: dict) -> dict:
    return _specular(ksk, inputs, params)


@reference("skin_cook_torrance")
def skin_cook_torrance(inputs: dict, params: dict) -> dict:
    return _specular(cook_torrance, inputs, params)


# -- backside translucency -------------------------------------------------------------------

def transmit(n, l, radiance, sigma, t) -> np.ndarray:
    """Light from behind: radiance max(-N.L, 0) exp(-sigma t), (H, W, 3)."""
    back = np.maximum(-dot(n, l), 0.0)[..., None]
    return radiance * back * np.exp(-sigma * np.asarray(t, np.float64)[..., None])


@reference("skin_translucency_thickness")
def skin_translucency_thickness(inputs: dict, params: dict) -> dict:
    n, p = _surface(inputs, params)
    th = inputs["thickness"].astype(np.float64)
    total = 0.0
    for i in range(1, params["light_count"] + 1):
        l = normalize(_vec(params, f"light{i}_pos") - p)
        total = total + transmit(n, l, _vec(params, f"light{i}_color"), _vec(params, "sigma"),
                                 th[..., 0])
    return {"translucency": rgba(_vec(params, "tint") * total * th[..., 3:4])}


def shadow_thickness(inputs: dict, params: dict) -> np.ndarray:
    """Distance through the object along the light vector: |P - light| minus the first-hit
    distance the dual-paraboloid map holds in that direction (bilinear, clamp to edge), >= 0."""
    from .jitter import bilinear
    _, p = _surface(inputs, params)
    d = p - _vec(params, "light_pos")
    dist = np.linalg.norm(d, axis=-1)
    v = d / dist[..., None]
    s = v[..., :2] / (1.0 + np.abs(v[..., 2:3])) * 0.5 + 0.5     # Brabec et al. 2002
    sm = bilinear(inputs["shadow_map"], s[..., 0], s[..., 1])
    d_in = params["far"] * np.where(v[..., 2] <= 0, sm[..., 0], sm[..., 1])
    return np.maximum(dist - d_in, 0.0), v


def shadow_sensitivity(inputs: dict, params: dict) -> float:
    """Largest change of the output per texel of shadow-map uv on skin pixels with t > 0:
    sigma x output x the spread of the 4 map texels read, in metres (the tolerance's reason,
    techniques/skin_translucency_shadow/technique.toml, multiplies it by the uv error)."""
    _, p = _surface(inputs, params)
    d = p - _vec(params, "light_pos")
    v = d / np.linalg.norm(d, axis=-1, keepdims=True)
    s = v[..., :2] / (1.0 + np.abs(v[..., 2:3])) * 0.5 + 0.5
    sm = inputs["shadow_map"].astype(np.float64)
    h, w = sm.shape[:2]
    x0 = np.clip(np.floor(s[..., 0] * w - 0.5).astype(int), 0, w - 2)
    y0 = np.clip(np.floor(s[..., 1] * h - 0.5).astype(int), 0, h - 2)
    ch = np.where(v[..., 2] <= 0, 0, 1)
    q = np.stack([sm[y0 + j, x0 + i, ch] for i in (0, 1) for j in (0, 1)], -1)
    jump = params["far"] * (q.max(-1) - q.min(-1))
    out = skin_translucency_shadow(inputs, params)["translucency"][..., :3]
    sens = np.max(_vec(params, "sigma") * out, -1) * jump
    return float(np.max(np.where(shadow_thickness(inputs, params)[0] > 0, sens, 0.0)))


@reference("skin_translucency_shadow")
def skin_translucency_shadow(inputs: dict, params: dict) -> dict:
    n, _ = _surface(inputs, params)
    t, v = shadow_thickness(inputs, params)
    light = transmit(n, -v, _vec(params, "light_color"), _vec(params, "sigma"), t)
    mask = inputs["object_id"][..., 2:3].astype(np.float64)
    return {"translucency": rgba(_vec(params, "tint") * light * mask)}


# -- screen-space subsurface scattering ------------------------------------------------------

VARIANCES = np.array([v for v, _ in SKIN_PROFILE])            # mm^2
WEIGHTS = np.array([w for _, w in SKIN_PROFILE])               # (6, 3)


def profile(r: np.ndarray) -> np.ndarray:
    """R(r) = sum_i w_i exp(-r^2 / 2 v_i) / (2 pi v_i), per channel: (..., 3), r in mm."""
    r = np.asarray(r, np.float64)[..., None]
    g = np.exp(-r * r / (2 * VARIANCES)) / (2 * np.pi * VARIANCES)          # (..., 6)
    return g @ WEIGHTS


def profile_mass(a: np.ndarray) -> np.ndarray:
    """Integral of R over the disc of radius a: sum_i w_i (1 - exp(-a^2 / 2 v_i))."""
    a = np.asarray(a, np.float64)[..., None]
    return -np.expm1(-a * a / (2 * VARIANCES)) @ WEIGHTS


def skin_bit(a: np.ndarray) -> np.ndarray:
    return np.round(np.asarray(a, np.float64) * 255.0).astype(int) % 2


def annulus(d: np.ndarray) -> np.ndarray:
    """Unit-disc offsets -> the annulus [1/3, 1], preserving area: |d'|^2 = 1/9 + 8/9 |d|^2."""
    r2 = np.sum(d * d, -1, keepdims=True)
    return d * np.sqrt((1.0 + 8.0 * r2) / (9.0 * r2))


def sss_taps(patterns: int, poisson: bool) -> np.ndarray:
    """(K, 8, 2) tap offsets in the unit annulus [1/3, 1]."""
    return annulus(alternating_table(patterns, 8, "poisson" if poisson else "uniform"))


def masked_bilinear(light: np.ndarray, x: np.ndarray, y: np.ndarray):
    """Bilinear sample at texel position (x, y) (centres at +0.5, clamp to edge), each texel
    weighted by its skin bit: (sum w m rgb, sum w m)."""
    h, w = light.shape[:2]
    q, r = x - 0.5, y - 0.5
    x0, y0 = np.floor(q), np.floor(r)
    fx, fy = q - x0, r - y0
    rgb, kept = 0.0, 0.0
    for dx, wx in ((0, 1 - fx), (1, fx)):
        for dy, wy in ((0, 1 - fy), (1, fy)):
            xi = np.clip(x0 + dx, 0, w - 1).astype(int)
            yi = np.clip(y0 + dy, 0, h - 1).astype(int)
            t = light[yi, xi].astype(np.float64)
            wt = wx * wy * skin_bit(t[..., 3])
            rgb = rgb + wt[..., None] * t[..., :3]
            kept = kept + wt
    return rgb, kept


def quad_diff(a: np.ndarray, axis: int) -> np.ndarray:
    """The 2x2-quad difference along `axis` (1 = x, 0 = y): a[p | 1] - a[p & ~1], clamped."""
    n = a.shape[axis]
    idx = np.arange(n)
    hi = np.take(a, np.minimum(idx | 1, n - 1), axis=axis)
    lo = np.take(a, idx & ~1, axis=axis)
    return hi - lo


def sss_radius(depth: np.ndarray, params: dict, height: int):
    """(kernel radius R in mm, pixels per mm in x and y) per pixel, from the depth buffer."""
    z = depth[..., 0].astype(np.float64)
    s = z * 2.0 * np.tan(np.radians(params["fov_y"]) / 2) / height
    fx = np.hypot(s, quad_diff(depth[..., 0].astype(np.float64), 1))
    fy = np.hypot(s, quad_diff(depth[..., 0].astype(np.float64), 0))
    ppm = params["world_per_mm"] / np.stack([fx, fy], -1)
    r = np.minimum(params["radius"], params["max_radius"] / np.max(ppm, -1))
    return r, ppm


@reference("skin_sss_screen")
def skin_sss_screen(inputs: dict, params: dict) -> dict:
    light = inputs["light"].astype(np.float64)
    h, w = light.shape[:2]
    x, y = pixel_grid(h, w)
    r, ppm = sss_radius(inputs["depth"], params, h)
    taps = sss_taps(params["patterns"], params["poisson"])[pattern_index(x, y, params["patterns"])]
    acc = profile_mass(r / 3) * light[..., :3]                      # centre cell, this texel
    wsum = profile_mass(r / 3)
    cell = np.pi * r * r / 9
    for j in range(8):
        d = taps[..., j, :]
        wt = cell[..., None] * profile(np.hypot(d[..., 0], d[..., 1]) * r)
        rgb, kept = masked_bilinear(light, x + 0.5 + d[..., 0] * r * ppm[..., 0],
                                    y + 0.5 + d[..., 1] * r * ppm[..., 1])
        acc = acc + wt * rgb
        wsum = wsum + wt * kept[..., None]
    out = np.where(skin_bit(light[..., 3:4]) == 1, acc / wsum, light[..., :3])
    return {"scattered": rgba(out)}


# -- texture-space diffusion -----------------------------------------------------------------

@reference("skin_sss_texture_blur")
def skin_sss_texture_blur(inputs: dict, params: dict) -> dict:
    """One separable step of GPU Gems 3 ch. 14.4's chain: 7 bilinear taps sigma_uv apart along
    u or v, sigma_uv = sqrt(variance) world_per_mm stretch, weights the unit-bin masses of
    N(0, 1) (listing 14-5's curve, renormalised)."""
    from ..tables.skin import gauss_bins
    from .jitter import bilinear
    tex = inputs["irradiance"]
    st = inputs["stretch"].astype(np.float64)
    h, w = tex.shape[:2]
    x, y = pixel_grid(h, w)
    u, v = (x + 0.5) / w, (y + 0.5) / h
    axis = 1 if params["vertical"] else 0
    step = np.sqrt(params["variance"]) * params["world_per_mm"] * st[..., axis]
    out = 0.0
    for k, c in enumerate(gauss_bins()):
        off = (k - 3) * step
        out = out + c * (bilinear(tex, u, v + off) if axis else bilinear(tex, u + off, v))
    return {"blurred": rgba(out[..., :3])}
