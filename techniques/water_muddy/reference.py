"""water_muddy's reference (seed slide 105): muddy water, ocean and swamp light mixed by the
splash grid's speed, the skybox cube's reflection; numpy float64 from the formulas
(technique.toml's summary), never from the templates. The ocean's light from below is
shadergen/reference/water_optics.py's; the grid shadergen/reference/water_ns.py's; the cube's
face selection GL 4.5 core section 8.13, table 8.19."""
from __future__ import annotations

import numpy as np

from shadergen.reference import reference, rgba
from shadergen.reference.optics import schlick   # Schlick 1994 from an IOR
from shadergen.reference.texture import sample_linear
from shadergen.reference.water_ns import cell_size, grid_pos, sample_texel
from shadergen.reference.water_optics import WaterPixel, underwater_light


def smoothstep(e0, e1, x):
    t = np.clip((x - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def skybox(sky: np.ndarray, d: np.ndarray) -> np.ndarray:
    """The cube, six faces side by side (fw = floor(width / 6)), texel i at s = i / (fw - 1)."""
    h, w = sky.shape[:2]
    a = np.abs(d)
    x, y, z = d[..., 0], d[..., 1], d[..., 2]
    on_x = (a[..., 0] >= a[..., 1]) & (a[..., 0] >= a[..., 2])
    on_y = ~on_x & (a[..., 1] >= a[..., 2])
    face = np.where(on_x, np.where(x >= 0, 0, 1),
                    np.where(on_y, np.where(y >= 0, 2, 3), np.where(z >= 0, 4, 5)))
    sc = np.where(on_x, np.where(x >= 0, -z, z), np.where(on_y, x, np.where(z >= 0, x, -x)))
    tc = np.where(on_x, -y, np.where(on_y, np.where(y >= 0, z, -z), -y))
    ma = np.where(on_x, a[..., 0], np.where(on_y, a[..., 1], a[..., 2]))
    s = np.clip(0.5 + 0.5 * sc / np.maximum(ma, 1e-8), 0.0, 1.0)
    t = np.clip(0.5 + 0.5 * tc / np.maximum(ma, 1e-8), 0.0, 1.0)
    fw = w // 6
    texel = np.stack([face * fw + 0.5 + s * (fw - 1), 0.5 + t * (h - 1)], -1)
    return sample_linear(sky, texel / np.array([w, h]))[..., :3]


@reference("water_muddy")
def water_muddy(inputs: dict, params: dict) -> dict:
    px = WaterPixel(inputs, params)
    under, dist = underwater_light(px, params)
    grid = inputs["velocity"].astype(np.float64)
    gh, gw = grid.shape[:2]
    eye = px.cam.eye[[0, 2]]
    xz = px.p[..., [0, 2]]
    v = sample_texel(grid, grid_pos(xz, eye, cell_size(params["extent"], gh, gw), gh, gw))
    half = 0.5 * params["extent"]
    near = 1.0 - smoothstep(params["fade_start"] * half, half, np.linalg.norm(xz - eye, axis=-1))
    stir = (near * np.clip(np.linalg.norm(v[..., :2], axis=-1) / params["dust_speed"],
                           0.0, 1.0))[..., None]
    murk = 1.0 - np.exp(-params["density"] * px.d[..., 3:4])
    swamp = sample_linear(px.blur, px.uv)[..., :3] * (1 - murk) \
        + np.asarray(params["murk_color"], float) * murk
    lower = under * (1 - stir) + swamp * stir
    r = px.i - 2.0 * np.sum(px.n * px.i, -1, keepdims=True) * px.n
    sky = params["sky_scale"] * skybox(inputs["sky"].astype(np.float64), r)
    f = schlick(np.clip(-np.sum(px.n * px.i, -1), 0.0, 1.0), params["ior"])[..., None]
    col = lower * (1 - f) + sky * f
    edge = np.clip(dist / params["edge_softness"], 0.0, 1.0)[..., None]
    out = px.bb[..., :3] * (1 - edge) + col * edge
    return {"color": rgba(np.where(px.water[..., None], out, px.bb[..., :3]))}
