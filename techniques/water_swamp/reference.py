"""water_swamp's reference (Drobot, seed slide 102): swamp water, our approximation of the
talk's (stated in technique.toml's summary), written from the formulas (numpy float64),
never from the templates."""
from __future__ import annotations

import numpy as np

from shadergen.reference import normalize, reference, rgba
from shadergen.reference.optics import refract, schlick   # Snell's law; Schlick 1994 from an IOR
from shadergen.reference.rgbm import rgbm_decode
from shadergen.reference.texture import pixel_uv, sample_linear
from shadergen.reference.water_optics import Camera, mirror
from shadergen.reference.ripples import ripples


def swamp_normal(xz: np.ndarray, params: dict) -> np.ndarray:
    """The swamp's own surface normal (slide 102, "different surface normals"): the still
    surface under its ripple octaves (shadergen/reference/ripples.py),
    N = normalize(-dh/dx, 1, -dh/dz)."""
    slope, _ = ripples(xz, params["time"], params["ripple_height"], params["ripple_length"],
                       params["ripple_speed"])
    n = np.stack([-slope[..., 0], np.ones(xz.shape[:-1]), -slope[..., 1]], -1)
    return normalize(n)


# -- swamp water (slide 102) -----------------------------------------------------------------
@reference("water_swamp")
def water_swamp(inputs: dict, params: dict) -> dict:
    s = inputs["surface"].astype(np.float64)
    h, w = s.shape[:2]
    cam = Camera(params, h, w)
    bb, blur = inputs["backbuffer"].astype(np.float64), inputs["swamp_blur"].astype(np.float64)
    p = s[..., :3]
    i = p - cam.eye
    i = normalize(i)
    nrm = swamp_normal(p[..., [0, 2]], params)            # its own normals, not the ocean's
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
    q = mirror(q, params)                                # in the water plane (y = 0)
    refl = sun * rgbm_decode(sample_linear(inputs["reflection"], cam.project(q)),
                             float(params["reflection_range"]))
    f = schlick(np.clip(-np.sum(nrm * i, -1), 0.0, 1.0), ior)[..., None]
    l = np.asarray(params["sun_dir"], float)
    spec = np.clip(r @ (normalize(l)), 0.0, 1.0)[..., None] ** params["shininess"]
    col = under * (1 - f) + refl * f + sun * spec * np.asarray(params["sun_color"], float)
    water = (s[..., 3] > 0.0)[..., None]
    return {"color": rgba(np.where(water, col, bb[..., :3]))}
