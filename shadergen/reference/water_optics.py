"""Optics of the water surface the water references share (Drobot, seed slides 86-98):
the camera (water_underwater, water_surface, water_caustics, water_swamp), the per-pixel
quantities of the surface passes and the light from below (water_underwater, water_surface).

Written from the formulas of the sources (numpy float64), never from the templates:
Snell's law and bilinear textures from reference/optics.py and reference/texture.py (shared
with glass); Schlick 1994 Fresnel; the light from below, caustics and swamp water are our
approximations of the talk's (its appendix is not in the seed), stated in each technique's
technique.toml summary and in docs/techniques.md.
"""
from __future__ import annotations

import numpy as np

from .. import camera
from . import normalize
from .optics import refract            # Snell's law in vector form
from .texture import pixel_uv, sample_linear

# -- optics of the surface (slides 86-98) ----------------------------------------------------
# Camera: shadergen/camera.py's convention (docs/camera.md) from the parameters eye, look_at,
# up (roll applied) and focal = 1/tan(fovy/2), aspect = output width / height. Light below the
# surface: our approximation of the talk's appendix, stated in water_underwater's
# technique.toml summary.


class Camera:
    """The water passes' camera from their parameters; degenerate cameras (the eye at the
    look-at point) normalize to zero vectors, as the shaders' safe_normalize does."""

    def __init__(self, params: dict, h: int, w: int):
        self.eye = np.asarray(params["eye"], float)
        self.basis = camera.basis(self.eye, params["look_at"], params.get("up", (0.0, 1.0, 0.0)),
                                  unit=lambda v: normalize(v))
        self.right, self.up, self.fwd = self.basis
        self.scale = np.array([params["focal"] * h / w, params["focal"]])

    def depth(self, q):
        return camera.depth(q, self.eye, self.basis)

    def project(self, q):
        return camera.project(q, self.eye, self.basis, self.scale)

    def reconstruct(self, uv, depth):
        return camera.reconstruct(uv, depth, self.eye, self.basis, self.scale)


def mirror(q: np.ndarray, params: dict) -> np.ndarray:
    """Points (..., 3) mirrored in the water plane `plane` (n . x = w in world space, n need
    not be unit; default (0, 1, 0, 0): the still surface y = 0) by shadergen/camera.py's
    mirror matrix."""
    plane = np.asarray(params.get("plane", (0.0, 1.0, 0.0, 0.0)), float)
    m = camera.mirror(plane[:3], plane[3] / np.linalg.norm(plane[:3]))
    return q @ m[:3, :3].T + m[:3, 3]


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
        self.i = normalize(i)
        nh = inputs["normal"].astype(np.float64)
        self.n = normalize(nh[..., :3])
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
    ext = np.asarray(params["extinction"], float)
    # slide 90: extinct(L, distanceToSurface): the sky light down to the sampled point (its
    # depth under the shaded surface point, y up), then up the ray (slide 88's ray length)
    below = np.maximum(px.p[..., 1] - cam.reconstruct(uvs[1], g[..., 3])[..., 1], 0.0)[..., None]
    light = light * np.exp(-ext * (below + dist))
    # scatter(sL, distanceToCamera, attackAngle): the camera is above the water, so the ray's
    # water part is D; the light scattered into it is the sky's at the depth of its middle,
    # D cos(theta_t) / 2, theta_t the refracted angle of the attack angle (Snell's law)
    cos_a = np.clip(-np.sum(px.n * px.i, -1), 0.0, 1.0)[..., None]
    sin_t = np.sqrt(1.0 - cos_a ** 2) / ior[1]
    inscatter = np.asarray(params["scatter_color"], float) * np.exp(
        -ext * 0.5 * dist * np.sqrt(1.0 - sin_t ** 2))
    keep = np.exp(-params["scattering"] * dist)
    return inscatter * (1 - keep) + light * keep, dist[..., 0]
