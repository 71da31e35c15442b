"""Water (Drobot, seed slides 78-111): Gerstner wave geometry and the RGBM8 HDR reflection
buffer.

Written from the formulas of the sources (numpy float64), never from the templates:
- Gerstner waves: GPU Gems 1 ch. 1 (M. Finch, "Effective Water Simulation from Physical
  Models", 2004), eq. 8-9 and 12, with the 2 pi factors the printed copies lost
  (../shared/TECHNIQUES.md s7): for wave i with amplitude A_i, wavelength L_i, speed s_i and
  unit direction D_i = (cos a_i, sin a_i), w_i = 2 pi / L_i, phi_i = s_i w_i,
  theta_i = w_i D_i.(x, y) + phi_i t, C_i = cos theta_i, S_i = sin theta_i,
  Q_i = Q / (w_i A_i numWaves) and
      P = (x + sum Q_i A_i D_i.x C_i, y + sum Q_i A_i D_i.y C_i, sum A_i S_i)
      N = (-sum D_i.x w_i A_i C_i, -sum D_i.y w_i A_i C_i, 1 - sum Q_i w_i A_i S_i).
  Shore fade-out (slide 81, "wave amplitude is attenuated with vertex distance to sea
  bottom"): every amplitude is scaled by f = saturate(depth / fade_depth) while Q_i keeps the
  open-water amplitude (otherwise Q_i A_i = Q / (w_i numWaves) would not fade). N treats f
  as locally constant, as Finch's normal does for its per-vertex depth. Eq. 12 is exact for
  one wave and drops the products between waves; the exact normal is cross(dP/dx, dP/dy).
- RGBM8 (TECHNIQUES.md s7, slide 86): for a range R, M = ceil(max(rgb / R) 255) / 255 (at
  least 1/255: black has no scale of its own), stored (rgb / (R M), M) in an RGBA8 target,
  which rounds each channel to k/255; decoded rgb = stored.rgb * M * R.
- Optics (slides 86-98, 102): Snell's law and bilinear textures as in reference/glass.py;
  Schlick 1994 Fresnel; the light from below, caustics and swamp water are our
  approximations of the talk's (its appendix is not in the seed), stated in each technique's
  technique.toml summary and in docs/techniques.md.
"""
from __future__ import annotations

import numpy as np

from . import reference, rgba
from .optics import refract, schlick   # Snell's law in vector form; Schlick 1994 from an IOR
from .texture import pixel_uv, sample_linear


# -- Gerstner waves ----------------------------------------------------------------------
def gerstner(xy: np.ndarray, depth: np.ndarray, params: dict):
    """(P, N, fade) at rest positions xy (..., 2): P (..., 3); N (..., 3), not normalized:
    Finch's eq. 12, or with params["exact_normal"] the cross product of the analytic
    partial derivatives dP/dx, dP/dy of the summed waves (eq. 10-11)."""
    n = int(params["waves"])
    amp, length = np.asarray(params["amplitude"], float), np.asarray(params["wavelength"], float)
    speed, angle = np.asarray(params["speed"], float), np.asarray(params["direction"], float)
    q, t = float(params["steepness"]), float(params["time"])
    f = np.clip(depth / params["fade_depth"], 0.0, 1.0)
    shape = xy.shape[:-1] + (3,)
    p, nrm = np.zeros(shape), np.zeros(shape)
    bx, ty = np.zeros(shape), np.zeros(shape)
    p[..., :2] = xy
    nrm[..., 2], bx[..., 0], ty[..., 1] = 1.0, 1.0, 1.0
    for i in range(n):
        w = 2.0 * np.pi / length[i]
        phi = speed[i] * w
        d = np.array([np.cos(angle[i]), np.sin(angle[i])])
        theta = w * (xy @ d) + phi * t
        c, s = np.cos(theta), np.sin(theta)
        qi = q / (w * amp[i] * n)
        a = f * amp[i]                                   # the faded amplitude
        p[..., 0] += qi * a * d[0] * c
        p[..., 1] += qi * a * d[1] * c
        p[..., 2] += a * s
        nrm[..., 0] -= d[0] * w * a * c
        nrm[..., 1] -= d[1] * w * a * c
        nrm[..., 2] -= qi * w * a * s
        for grad, k in ((bx, 0), (ty, 1)):               # d/dx (k = 0), d/dy (k = 1)
            grad[..., 0] -= qi * w * a * d[0] * d[k] * s
            grad[..., 1] -= qi * w * a * d[1] * d[k] * s
            grad[..., 2] += w * a * d[k] * c
    if params.get("exact_normal", False):
        nrm = np.cross(bx, ty)
    return p, nrm, f


@reference("water_gerstner")
def water_gerstner(inputs: dict, params: dict) -> dict:
    g = inputs["grid"].astype(np.float64)
    p, nrm, f = gerstner(g[..., :2], g[..., 2], params)
    n = nrm / np.linalg.norm(nrm, axis=-1, keepdims=True)
    return {"position": np.concatenate([p, f[..., None]], -1), "normal": rgba(n)}


# -- RGBM8 -------------------------------------------------------------------------------
def rgbm_scale(rgb: np.ndarray, r: float) -> np.ndarray:
    """M = ceil(max(rgb / R) * 255) / 255, kept in [1/255, 1] (rgb beyond R saturates)."""
    k = np.ceil(np.max(rgb, axis=-1) / r * 255.0)
    return np.clip(k, 1.0, 255.0) / 255.0


def rgbm_encode(rgb: np.ndarray, r: float) -> np.ndarray:
    """What the encode pass writes (before the RGBA8 target rounds it): (rgb / (R M), M)."""
    m = rgbm_scale(rgb, r)
    return np.concatenate([np.clip(rgb / (r * m[..., None]), 0.0, 1.0), m[..., None]], -1)


def unorm8(x: np.ndarray) -> np.ndarray:
    """An RGBA8 target's store: round(255 x) / 255 of the clamped value (GL 4.5 s2.3.5.1)."""
    return np.round(np.clip(x, 0.0, 1.0) * 255.0) / 255.0


def rgbm_decode(rgbm: np.ndarray, r: float) -> np.ndarray:
    return rgbm[..., :3] * rgbm[..., 3:4] * r


def rgbm_round_trip(rgb: np.ndarray, r: float) -> np.ndarray:
    """The HDR colour an RGBM8 buffer gives back: encode, store in 8 bits, decode."""
    return rgbm_decode(unorm8(rgbm_encode(rgb, r)), r)


@reference("water_rgbm_encode")
def water_rgbm_encode(inputs: dict, params: dict) -> dict:
    rgb = inputs["hdr"][..., :3].astype(np.float64)
    return {"rgbm": rgbm_encode(rgb, float(params["range"]))}


@reference("water_rgbm_decode")
def water_rgbm_decode(inputs: dict, params: dict) -> dict:
    rgbm = inputs["rgbm"].astype(np.float64)
    return {"hdr": rgba(rgbm_decode(rgbm, float(params["range"])))}


# -- optics of the surface (slides 86-98) ----------------------------------------------------
# Camera: basis from eye and look-at with y up; symmetric perspective, focal = 1/tan(fovy/2),
# aspect = output width / height. Light below the surface: our approximation of the talk's
# appendix, stated in water_underwater's technique.toml summary.


class Camera:
    def __init__(self, params: dict, h: int, w: int):
        self.eye = np.asarray(params["eye"], float)
        f = np.asarray(params["look_at"], float) - self.eye
        self.fwd = f / np.linalg.norm(f)
        r = np.cross(self.fwd, [0.0, 1.0, 0.0])
        self.right = r / np.linalg.norm(r)
        self.up = np.cross(self.right, self.fwd)
        self.scale = np.array([params["focal"] * h / w, params["focal"]])

    def depth(self, q):
        return (q - self.eye) @ self.fwd

    def project(self, q):
        v = q - self.eye
        z = np.maximum(v @ self.fwd, 1e-4)[..., None]
        return 0.5 + 0.5 * self.scale * np.stack([v @ self.right, v @ self.up], -1) / z

    def reconstruct(self, uv, depth):
        s = (2.0 * uv - 1.0) / self.scale
        ray = self.fwd + s[..., :1] * self.right + s[..., 1:] * self.up
        return self.eye + depth[..., None] * ray


class WaterPixel:
    """Per-pixel quantities of the water passes: surface point, eye ray, normal, depths."""

    def __init__(self, inputs: dict, params: dict):
        s = inputs["surface"].astype(np.float64)
        h, w = s.shape[:2]
        self.cam = Camera(params, h, w)
        self.bb = inputs["backbuffer"].astype(np.float64)
        self.blur = inputs["backbuffer_blur"].astype(np.float64)
        self.water = s[..., 3] > 0.0
        self.p = s[..., :3]
        i = self.p - self.cam.eye
        self.i = i / np.linalg.norm(i, axis=-1, keepdims=True)
        nh = inputs["normal"].astype(np.float64)
        self.n = nh[..., :3] / np.linalg.norm(nh[..., :3], axis=-1, keepdims=True)
        self.height = nh[..., 3]
        self.d = inputs["depth"].astype(np.float64)
        self.uv = pixel_uv(h, w)


def underwater_light(px: WaterPixel, params: dict):
    """(rgb, D): refracted back buffer (3 iors), masked, Tyndall-blurred, extinct, scattered."""
    cam, path = px.cam, px.d[..., 3:4]
    ior = params["ior"] + params["dispersion"] * np.array([-0.5, 0.0, 0.5])
    uvs = [cam.project(px.p + path * refract(px.i, px.n, 1.0 / e)) for e in ior]
    mask = np.clip((sample_linear(px.bb, uvs[1])[..., 3] - cam.depth(px.p))
                   / params["mask_softness"], 0.0, 1.0)[..., None]
    uvs = [px.uv * (1 - mask) + uv * mask for uv in uvs]
    g = sample_linear(px.bb, uvs[1])
    dist = np.linalg.norm(cam.reconstruct(uvs[1], g[..., 3]) - px.p, axis=-1)[..., None]
    sharp = np.stack([sample_linear(px.bb, uvs[c])[..., c] for c in range(3)], -1)
    blurred = np.stack([sample_linear(px.blur, uvs[c])[..., c] for c in range(3)], -1)
    t = np.clip(dist / params["tyndall_distance"], 0.0, 1.0)
    light = sharp * (1 - t) + blurred * t
    light = light * np.exp(-np.asarray(params["extinction"], float) * dist)
    keep = np.exp(-params["scattering"] * dist)
    return np.asarray(params["scatter_color"], float) * (1 - keep) + light * keep, dist[..., 0]


@reference("water_underwater")
def water_underwater(inputs: dict, params: dict) -> dict:
    px = WaterPixel(inputs, params)
    light, dist = underwater_light(px, params)
    rgb = np.where(px.water[..., None], light, px.bb[..., :3])
    return {"color": np.concatenate([rgb, np.where(px.water, dist, 0.0)[..., None]], -1)}


def sun_specular(r: np.ndarray, params: dict) -> np.ndarray:
    """Mean of `lobes` Phong lobes pow(saturate(R.L_k), shininess) with L_k on a ring of
    sun_radius (small-angle offset, renormalized) around the sun direction."""
    sun = np.asarray(params["sun_dir"], float)
    sun = sun / np.linalg.norm(sun)
    t1 = np.cross(sun, [0.0, 1.0, 0.0])
    t1 = t1 / np.linalg.norm(t1)
    t2 = np.cross(t1, sun)
    k = int(params["lobes"])
    radius = 0.0 if k == 1 else params["sun_radius"]
    total = 0.0
    for j in range(k):
        a = 2.0 * np.pi * j / k
        lk = sun + radius * (np.cos(a) * t1 + np.sin(a) * t2)
        lk = lk / np.linalg.norm(lk)
        total = total + np.clip(r @ lk, 0.0, 1.0) ** params["shininess"]
    return total / k


@reference("water_surface")
def water_surface(inputs: dict, params: dict) -> dict:
    px = WaterPixel(inputs, params)
    under, dist = underwater_light(px, params)
    r = px.i - 2.0 * np.sum(px.n * px.i, -1, keepdims=True) * px.n
    q = px.p + params["reflect_distance"] * r
    q[..., 1] = -q[..., 1]                               # mirrored in the plane y = 0
    refl = rgbm_decode(sample_linear(inputs["reflection"], px.cam.project(q)),
                       float(params["reflection_range"]))
    f = schlick(np.clip(-np.sum(px.n * px.i, -1), 0.0, 1.0), params["ior"])[..., None]
    col = under * (1 - f) + refl * f
    col = col + np.asarray(params["sun_color"], float) * sun_specular(r, params)[..., None]
    crest = np.clip(px.height / params["foam_height"] - 1.0, 0.0, 1.0)
    shore = np.clip(1.0 - px.d[..., 2] / params["foam_depth"], 0.0, 1.0)
    contact = np.clip(1.0 - dist / params["foam_distance"], 0.0, 1.0)
    foam = (np.maximum(crest, np.maximum(shore, contact))
            * inputs["foam_map"][..., 0].astype(np.float64))[..., None]
    col = col * (1 - foam) + np.asarray(params["foam_color"], float) * foam
    edge = np.clip(dist / params["edge_softness"], 0.0, 1.0)[..., None]
    col = px.bb[..., :3] * (1 - edge) + col * edge
    return {"color": rgba(np.where(px.water[..., None], col, px.bb[..., :3]))}


# -- caustics (slide 95) ---------------------------------------------------------------------
def caustic_layer(q: np.ndarray) -> np.ndarray:
    """Bright lines where sin(x + 0.7 sin(0.8 y)) sin(y + 0.7 sin(0.9 x)) crosses zero."""
    a = np.sin(q[..., 0] + 0.7 * np.sin(0.8 * q[..., 1]))
    b = np.sin(q[..., 1] + 0.7 * np.sin(0.9 * q[..., 0]))
    return np.clip(1.0 - 3.0 * np.abs(a * b), 0.0, 1.0)


@reference("water_caustics")
def water_caustics(inputs: dict, params: dict) -> dict:
    bb = inputs["backbuffer"].astype(np.float64)
    h, w = bb.shape[:2]
    cam = Camera(params, h, w)
    q = cam.reconstruct(pixel_uv(h, w), bb[..., 3])
    below = np.maximum(-q[..., 1], 0.0)
    s = params["scale"]
    xz = q[..., [0, 2]] * s
    drift = np.asarray(params["drift"], float) * params["time"] * s
    turn = np.array([[0.5, -np.sqrt(0.75)], [np.sqrt(0.75), 0.5]])   # 60 degrees
    c = 0.5 * (caustic_layer(xz + drift[:2]) + caustic_layer(1.3 * xz @ turn.T + drift[2:]))
    light = (np.asarray(params["intensity"], float)
             * (c * np.clip(below / params["shore_fade"], 0.0, 1.0))[..., None]
             * np.exp(-np.asarray(params["extinction"], float) * below[..., None]))
    return {"color": np.concatenate([bb[..., :3] * (1.0 + light), bb[..., 3:]], -1)}


# -- swamp water (slide 102) -----------------------------------------------------------------
@reference("water_swamp")
def water_swamp(inputs: dict, params: dict) -> dict:
    s = inputs["surface"].astype(np.float64)
    h, w = s.shape[:2]
    cam = Camera(params, h, w)
    bb, blur = inputs["backbuffer"].astype(np.float64), inputs["swamp_blur"].astype(np.float64)
    p = s[..., :3]
    i = p - cam.eye
    i = i / np.linalg.norm(i, axis=-1, keepdims=True)
    nrm = inputs["normal"][..., :3].astype(np.float64)
    nrm = nrm / np.linalg.norm(nrm, axis=-1, keepdims=True)
    path = inputs["depth"][..., 3:4].astype(np.float64)
    ior = params["ior"]
    uv = cam.project(p + path * refract(i, nrm, 1.0 / ior))
    b = sample_linear(blur, uv)
    murk = 1.0 - np.exp(-params["density"] * path)
    refr = sample_linear(bb, uv)[..., :3] * (1 - murk) + b[..., :3] * murk
    floor = params["shadow_floor"]
    lit = np.asarray(params["murk_color"], float) * (floor + (1 - floor) * b[..., 3:4])
    under = refr * (1 - murk ** 2) + lit * murk ** 2
    sun = floor + (1 - floor) * sample_linear(blur, pixel_uv(h, w))[..., 3:4]
    r = i - 2.0 * np.sum(nrm * i, -1, keepdims=True) * nrm
    q = p + params["reflect_distance"] * r
    q[..., 1] = -q[..., 1]
    refl = sun * rgbm_decode(sample_linear(inputs["reflection"], cam.project(q)),
                             float(params["reflection_range"]))
    f = schlick(np.clip(-np.sum(nrm * i, -1), 0.0, 1.0), ior)[..., None]
    l = np.asarray(params["sun_dir"], float)
    spec = np.clip(r @ (l / np.linalg.norm(l)), 0.0, 1.0)[..., None] ** params["shininess"]
    col = under * (1 - f) + refl * f + sun * spec * np.asarray(params["sun_color"], float)
    water = (s[..., 3] > 0.0)[..., None]
    return {"color": rgba(np.where(water, col, bb[..., :3]))}
