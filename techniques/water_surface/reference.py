"""water_surface's reference (Drobot, seed slides 86-98): the whole water material pass --
light from below (shadergen/reference/water_optics.py), the RGBM8 planar reflection, Schlick
1994 Fresnel, the sun's lobes, foam and the soft edge -- written from the formulas (numpy
float64), never from the templates."""
from __future__ import annotations

import numpy as np

from shadergen.reference import normalize, reference, rgba
from shadergen.reference.optics import schlick   # Schlick 1994 from an IOR
from shadergen.reference.rgbm import rgbm_decode
from shadergen.reference.texture import sample_linear
from shadergen.reference.water_optics import WaterPixel, mirror, underwater_light


def sun_specular(r: np.ndarray, params: dict) -> np.ndarray:
    """Mean of `lobes` Phong lobes pow(saturate(R.L_k), shininess) with L_k on a ring of
    sun_radius (small-angle offset, renormalized) around the sun direction."""
    sun = np.asarray(params["sun_dir"], float)
    sun = normalize(sun)
    t1 = np.cross(sun, [0.0, 1.0, 0.0])
    t1 = normalize(t1)
    t2 = np.cross(t1, sun)
    k = int(params["lobes"])
    radius = 0.0 if k == 1 else params["sun_radius"]
    total = 0.0
    for j in range(k):
        a = 2.0 * np.pi * j / k
        lk = sun + radius * (np.cos(a) * t1 + np.sin(a) * t2)
        lk = normalize(lk)
        total = total + np.clip(r @ lk, 0.0, 1.0) ** params["shininess"]
    return total / k


@reference("water_surface")
def water_surface(inputs: dict, params: dict) -> dict:
    px = WaterPixel(inputs, params)
    under, dist = underwater_light(px, params)
    r = px.i - 2.0 * np.sum(px.n * px.i, -1, keepdims=True) * px.n
    q = px.p + params["reflect_distance"] * r
    q = mirror(q, params)                                # in the water plane (y = 0)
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
