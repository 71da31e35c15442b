"""The picture of water_gerstner_mesh in docs/techniques.md (#11): the geometry pass drawn by
GL (llvmpipe) under validation's pitched and rolled camera -- the position (xyz as colour),
the normal, and the pixels the raster comparison leaves out at silhouettes (white) -- at
512x384: python benchmarks/geometry_pictures.py -> docs/img/water_gerstner_mesh.png"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from shadergen import api, geometry
from shadergen.catalog import techniques
from shadergen.geometry_validate import shade_reference
from shadergen.plan import uniform_name
from shadergen.reference import REFERENCES
from shadergen.render import render_geometry_fragment, render_variant
from shadergen.report import Display, write_png
from shadergen.runners import get_runner

IMG = Path(__file__).resolve().parents[1] / "docs" / "img"


def main() -> int:
    name, grid, size = "water_gerstner_mesh", (48, 32), (512, 384)
    t = techniques()[name]
    params = {n: p.default for n, p in t.params.items()}
    inputs = api.default_inputs(name, size=grid)
    ref = REFERENCES[name](inputs, params)
    tris = geometry.MESHES["grid"](*grid)
    mvp = geometry.View().model_view_proj(size)
    vis = geometry.rasterize(geometry.clip_positions(ref["position"], mvp), tris, size)
    v = api._variant(name, "glsl", params)
    drawn = get_runner("glsl").draw_mesh(
        render_variant(v), render_geometry_fragment(v, "raster"), inputs, tris,
        {uniform_name(p.name): (p.type, p.value) for p in v.uniforms}, mvp,
        list(t.geometry["targets"]), size, t.geometry)
    pixels = shade_reference(name, {o: geometry.interpolate(vis, ref[o]) for o in t.outputs},
                             params)
    pos = drawn["position"].copy()
    pos[..., :3] = (pos[..., :3] - [-16.0, -12.0, -0.6]) / [32.0, 24.0, 1.2]
    nrm = drawn["normal"].copy()
    nrm[..., :3] = nrm[..., :3] * 0.5 + 0.5
    sil = geometry.silhouette(vis, tris) & vis.covered
    mask = np.repeat(sil[..., None], 4, -1).astype(np.float64) * 0.9 + \
        0.1 * np.abs(pixels["normal"])
    panels = [np.asarray(Display(p, 3)(p))[::-1] for p in (pos, nrm, mask)]
    gap = np.full((size[1], 4, 3), 255, np.uint8)
    write_png(IMG / f"{name}.png", np.concatenate([panels[0], gap, panels[1], gap, panels[2]], 1))
    print("wrote", IMG / f"{name}.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
