"""water_ns_normal (seed slide 84): the splash grid's pressure as a height field, its slope
blended into the surface normal with a weight fading away from the camera; numpy float64 from
the formulas (technique.toml's summary; the grid: shadergen/reference/water_ns.py)."""
from __future__ import annotations

import numpy as np

from shadergen.reference import normalize, reference
from shadergen.reference.water_ns import cell_size, grid_pos, sample_texel


def smoothstep(e0, e1, x):
    t = np.clip((x - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


@reference("water_ns_normal")
def water_ns_normal(inputs: dict, params: dict) -> dict:
    s = inputs["surface"].astype(np.float64)
    base = inputs["normal"].astype(np.float64)
    grid = inputs["velocity"].astype(np.float64)
    gh, gw = grid.shape[:2]
    cell = cell_size(params["extent"], gh, gw)
    eye = np.asarray(params["eye"], float)[[0, 2]]
    xz = s[..., [0, 2]]
    pos = grid_pos(xz, eye, cell, gh, gw)
    k = params["height_scale"]

    def p_at(off):
        return sample_texel(grid, pos + np.asarray(off, float))[..., 2]

    h = k * p_at((0, 0))
    slope = k * np.stack([p_at((1, 0)) - p_at((-1, 0)), p_at((0, 1)) - p_at((0, -1))], -1) \
        / (2.0 * cell)
    half = 0.5 * params["extent"]
    w = 1.0 - smoothstep(params["fade_start"] * half, half, np.linalg.norm(xz - eye, axis=-1))
    n = normalize(base[..., :3] + w[..., None] * np.stack(
        [-slope[..., 0], np.zeros_like(h), -slope[..., 1]], -1))
    out = np.concatenate([n, (base[..., 3] + w * h)[..., None]], -1)
    water = (s[..., 3] > 0.0)[..., None]
    return {"normal": np.where(water, out, base)}
