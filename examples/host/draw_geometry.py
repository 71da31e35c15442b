#!/usr/bin/env python3
"""Draw a shadergen pack's geometry passes knowing only the pack: manifest.json, the sources
and the mesh files (docs/geometry.md, docs/pack.md "Geometry passes").

    python examples/host/draw_geometry.py PACK_DIR --out DIR [--target glsl|glsl_es]

Imports numpy, moderngl, the standard library and render.py beside it, nothing of
shadergen. For every variant of the target with a `geometry` key and a fragment program (the
GL targets draw; OpenCL's vertex kernel has no rasterization), it does what an engine does
with the manifest alone:

- the vertex buffer: `geometry.mesh.file`, float32 RGBA per vertex (little-endian), W x H
  = `mesh.vertices` in row order; the attributes at `vertex_layout` (location, stride 16,
  offset 0, one per vertex);
- the index buffer from the mesh `generator` as the manifest documents it (`grid`: per cell
  with corner i = y W + x the triangles (i, i+1, i+W) and (i+1, i+W+1, i+W), uint32);
- the program: the vertex program (`file`) and the fragment program (`geometry.fragment.file`),
  linked; uniforms set by name with the manifest's defaults; `sg_grid` = (W, H) (the vertex
  program's) and `sg_size` = the target size (the fragment program's); `sg_model_view_proj` =
  the camera's `validation_view` matrix (row-major, so uploaded transposed), drawn at its `size`;
- the pipeline: colour targets `fragment.outputs` (RGBA32F at `location`, cleared to
  `clear`), a depth32f buffer cleared to `depth_clear`, depth test / write, cull with
  counter-clockwise front faces, no blend, triangles.

Writes DIR/<material>.<slot>.<target>.npz (each target's (H, W, 4) float32, row 0 = bottom of the
picture) and DIR/<material>.<slot>.<target>.png of the first target (xyz * 0.5 + 0.5).
Exit codes: 0 drawn, 2 the pack is unusable (manifest, files), 3 no OpenGL 4.5 context,
4 a program does not compile.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
# the frame host beside it: the same error (exit 2 for a bad pack) and PNG writer
from render import HostError, write_png  # noqa: E402

EXIT_BACKEND, EXIT_RUN = 3, 4


def grid_indices(w: int, h: int) -> np.ndarray:
    """The `grid` generator, from the manifest's documentation of it."""
    y, x = np.mgrid[0:h - 1, 0:w - 1]
    i = (y * w + x).ravel()
    cells = np.stack([np.stack([i, i + 1, i + w], -1), np.stack([i + 1, i + w + 1, i + w], -1)],
                     1)
    return cells.reshape(-1, 3).astype(np.uint32)


GENERATORS = {"grid": grid_indices}


def read(pack: Path, rel: str) -> bytes:
    path = (pack / rel).resolve()
    if pack.resolve() not in path.parents:
        raise HostError(f"{rel} lies outside the pack")
    try:
        return path.read_bytes()
    except OSError as e:
        raise HostError(f"{pack}/{rel}: {e.strerror}")


def draw(ctx, pack: Path, v: dict) -> dict[str, np.ndarray]:
    import moderngl
    g = v["geometry"]
    mesh, frag = g["mesh"], g["fragment"]
    w, h = mesh["vertices"]
    verts = np.frombuffer(read(pack, mesh["file"]), "<f4")
    if verts.size != w * h * 4:
        raise HostError(f"{mesh['file']}: {verts.size // 4} vertices, the manifest says {w}x{h}")
    if mesh["generator"] not in GENERATORS:
        raise HostError(f"unknown mesh generator {mesh['generator']!r}")
    indices = GENERATORS[mesh["generator"]](w, h)
    view = g["camera"]["validation_view"]
    size = tuple(view["size"])
    try:
        prog = ctx.program(vertex_shader=read(pack, v["file"]).decode(),
                           fragment_shader=read(pack, frag["file"]).decode())
    except moderngl.Error as e:
        raise HostError(f"{v['file']} + {frag['file']} do not link: {e}", EXIT_RUN)
    for u in v["uniforms"]:
        if u["name"] in prog:
            val = u["default"]
            prog[u["name"]].value = tuple(val) if isinstance(val, list) else val
    if "sg_grid" in prog:        # the vertex program's vertex grid
        prog["sg_grid"].value = (w, h)
    if "sg_size" in prog:        # the fragment program's target size
        prog["sg_size"].value = size
    mvp = np.asarray(view["model_view_proj"], np.float32)
    prog[g["camera"]["uniform"]].value = tuple(mvp.T.ravel())   # column-major mat4
    vbo = ctx.buffer(verts.tobytes())
    ibo = ctx.buffer(indices.tobytes())
    layout = [(vbo, "4f", a["attribute"]) for a in g["vertex_layout"] if a["attribute"] in prog]
    if len(g["vertex_layout"]) != 1:
        raise HostError("this host reads one vertex buffer per pass")
    outs = sorted(frag["outputs"], key=lambda o: o["location"])
    colors = [ctx.texture(size, 4, dtype="f4") for _ in outs]
    depth = ctx.depth_texture(size)
    fbo = ctx.framebuffer(color_attachments=colors, depth_attachment=depth)
    fbo.use()
    ctx.viewport = (0, 0, *size)
    if any(o["clear"] != outs[0]["clear"] for o in outs):
        raise HostError(f"{v['file']}: targets with different clear values (this host clears "
                        f"all at once)")
    fbo.clear(*outs[0]["clear"], depth=g["pipeline"]["depth_clear"])
    p = g["pipeline"]
    flags = 0
    if p["depth_test"] != "none":
        flags |= moderngl.DEPTH_TEST
        ctx.depth_func = {"less": "<", "less_equal": "<="}[p["depth_test"]]
    if p["cull"] != "none":
        flags |= moderngl.CULL_FACE
        ctx.front_face, ctx.cull_face = p["front_face"], p["cull"]
    ctx.enable_only(flags)
    fbo.depth_mask = p["depth_write"]
    vao = ctx.vertex_array(prog, layout, index_buffer=ibo, index_element_size=4)
    vao.render(moderngl.TRIANGLES, vertices=indices.size)
    out = {o["name"]: np.frombuffer(fbo.read(components=4, dtype="f4", attachment=i),
                                    np.float32).reshape(size[1], size[0], 4).copy()
           for i, o in enumerate(outs)}
    for x in [vao, fbo, depth, vbo, ibo, prog] + colors:
        x.release()
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("pack", type=Path)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--target", default="glsl", choices=["glsl", "glsl_es"])
    args = ap.parse_args(argv)
    try:
        return run(args)
    except HostError as e:
        print(f"error: {e}", file=sys.stderr)
        return e.code


def run(args) -> int:
    try:
        m = json.loads(read(args.pack, "manifest.json"))
    except json.JSONDecodeError as e:
        raise HostError(f"manifest.json is not JSON: {e}")
    passes = [v for v in m.get("variants", []) if v.get("target") == args.target
              and isinstance(v.get("geometry"), dict) and "fragment" in v["geometry"]]
    if not passes:
        raise HostError(f"the pack has no {args.target} geometry pass")
    try:
        import moderngl
        kw = {"require": 450, "backend": os.environ.get("SHADERGEN_GL_BACKEND", "egl")}
        ctx = moderngl.create_standalone_context(**{k: x for k, x in kw.items() if x})
    except Exception as e:
        raise HostError(f"no OpenGL 4.5 context: {e}", EXIT_BACKEND)
    args.out.mkdir(parents=True, exist_ok=True)
    for v in passes:
        out = draw(ctx, args.pack, v)
        stem = f"{v['material']}.{v['slot']}"
        np.savez(args.out / f"{stem}.{args.target}.npz", **out)
        first = out[v["geometry"]["fragment"]["outputs"][0]["name"]]
        rgb = np.clip(first[..., :3] * 0.5 + 0.5, 0.0, 1.0)[::-1]      # PNG: top row first
        write_png(args.out / f"{stem}.{args.target}.png",
                  np.ascontiguousarray(np.round(rgb * 255.0), np.uint8))
        print(f"drew {stem} ({args.target}): {', '.join(out)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
