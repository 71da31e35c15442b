"""Helpers the fully transparent surfaces share (Drobot, seed slides 27-31): the glass's
G-buffer (``Surface``), projection onto the back buffer, masked refraction through it, the back
buffer as a sphere map, and the continuous lookup into its pyramid. The references themselves
are techniques/refraction_masked, reflection_spheremap, reflection_dual_paraboloid,
glass_fresnel and translucency_lerp (``reference.py`` of each).

Written from the formulas of the sources (numpy float64), never from the templates:
- refraction: Snell's law in vector form, T = eta I + (eta c - sqrt(k)) N with c = -N.I and
  k = 1 - eta^2 (1 - c^2) (zero on total internal reflection); reflection R = I - 2 (N.I) N.
- refraction masking: GPU Gems 2 ch. 19 (T. Sousa, "Generic Refraction Simulation"): the
  perturbed sample A and the unperturbed B blend as B * mask + A * (1 - mask), where mask marks
  pixels that must not be refracted (objects in front of the refracting surface). Our mask comes
  from the depth the back buffer keeps in alpha (slide 27):
  mask = saturate((surface depth - depth at A) / softness).
- sphere map: OpenGL 1.2 specification s2.10.4 (GL_SPHERE_MAP), with eye-space unit r:
  m = 2 sqrt(rx^2 + ry^2 + (rz + 1)^2), (s, t) = (rx / m + 1/2, ry / m + 1/2).
- textures: OpenGL 4.5 core s8.14.2 (nearest: texel floor(u * size); linear: weights from
  u * size - 1/2, texel centres at +1/2) with CLAMP_TO_EDGE.
"""
from __future__ import annotations

import numpy as np

from . import normalize, rgba
from .optics import reflect, refract
from .texture import sample_linear


def project(p: np.ndarray, proj) -> np.ndarray:
    """View-space point -> back-buffer uv through a symmetric perspective (proj = P00, P11)."""
    proj = np.asarray(proj, np.float64)
    return 0.5 + 0.5 * proj * p[..., :2] / np.maximum(-p[..., 2:3], 1e-4)


def sphere_map_uv(r: np.ndarray) -> np.ndarray:
    m = 2.0 * np.sqrt(r[..., 0] ** 2 + r[..., 1] ** 2 + (r[..., 2] + 1.0) ** 2)
    m = np.maximum(m, 1e-6)[..., None]
    return r[..., :2] / m + 0.5


def pyramid_sample(levels: list[np.ndarray], uv: np.ndarray, level: np.ndarray) -> np.ndarray:
    """Linear blend between the two pyramid levels around a continuous level (trilinear-like
    selection): weight of level i = max(0, 1 - |level - i|)."""
    out = 0.0
    for i, tex in enumerate(levels):
        wgt = np.clip(1.0 - np.abs(level - i), 0.0, 1.0)[..., None]
        out = out + wgt * sample_linear(tex, uv)[..., :3]
    return out


# -- the surface -------------------------------------------------------------------------
class Surface:
    """The per-pixel quantities every technique here starts from (G-buffer of the glass)."""

    def __init__(self, inputs: dict):
        nc = inputs["normal"].astype(np.float64)
        self.bg = inputs["backbuffer"].astype(np.float64)
        self.coverage = nc[..., 3]
        self.covered = self.coverage > 0.0
        safe = np.where(self.covered[..., None], nc[..., :3], np.array([0.0, 0.0, 1.0]))
        self.n = normalize(safe)
        self.p = inputs["position"][..., :3].astype(np.float64)
        self.i = normalize(self.p)                   # camera at the view-space origin
        self.depth = -self.p[..., 2]

    def compose(self, effect: np.ndarray) -> dict:
        """Over the glass: mix(back buffer, effect, coverage); elsewhere the back buffer."""
        cov = self.coverage[..., None]
        rgb = np.where(self.covered[..., None], self.bg[..., :3] * (1 - cov) + effect * cov,
                       self.bg[..., :3])
        return {"color": rgba(rgb)}


def masked_refraction(s: Surface, params: dict) -> np.ndarray:
    t = refract(s.i, s.n, 1.0 / params["ior"])
    uv = project(s.p + params["ray_length"] * t, params["proj"])
    a = sample_linear(s.bg, uv)
    mask = np.clip((s.depth - a[..., 3]) / params["mask_softness"], 0.0, 1.0)[..., None]
    return s.bg[..., :3] * mask + a[..., :3] * (1.0 - mask)


def glossy_backbuffer_reflection(s: Surface, inputs: dict, roughness: float) -> np.ndarray:
    uv = sphere_map_uv(reflect(s.i, s.n))
    levels = [inputs["backbuffer"], inputs["level1"], inputs["level2"], inputs["level3"]]
    return pyramid_sample(levels, uv, np.full(uv.shape[:-1], 3.0 * roughness))
