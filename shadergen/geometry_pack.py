"""What the pack says about a geometry pass (docs/pack.md, "Geometry passes"): the manifest's
`geometry` key of a vertex program's variant, and the fragment program shipped beside it.

Kept in its own key so the rest of the variant entry means what it means for every other
program. A host draws the pass from it alone: the mesh (a documented generator over the
mesh input's vertex grid), the vertex input layout, the camera uniform, the interface between
the stages, the fragment program and its render targets, and the pipeline state.
"""
from __future__ import annotations

import hashlib

from .plan import Variant

# the generators a [geometry] mesh names, as the manifest documents them (geometry.MESHES)
MESH_DOCS = {
    "grid": "the mesh input is a W x H vertex grid in row order (vertex i = row i // W, "
            "column i % W; sg_size = (W, H)); triangles per cell, corner i = y W + x: "
            "(i, i+1, i+W) and (i+1, i+W+1, i+W), uint32 indices, 2 (W-1) (H-1) triangles, "
            "counter-clockwise where x runs right and y up",
}
CAMERA = {"uniform": "sg_model_view_proj", "type": "mat4",
          "meaning": "projection * view: clip = M (position.xyz, 1) with column vectors, GL "
                     "clip space (z in [-w, w]); uploaded column-major (glUniformMatrix4fv "
                     "transpose = GL_FALSE)"}


# the vertex grid a pack ships for each geometry pass: validation's mesh input at this size
MESH_GRID = (48, 32)
# the view validation draws with, for a host that has no camera of its own (docs/geometry.md)
VIEW_SIZE = (512, 384)


def mesh_file(v: Variant) -> str:
    """The pack path of the pass's vertex buffer: validation's mesh input (seed 0) at
    MESH_GRID, float32 RGBA per vertex, little-endian, row order (vertex i at 16 i)."""
    return f"{v.material}/{v.slot}.mesh.f32"


def mesh_bytes(v: Variant) -> bytes:
    import numpy as np
    from .inputs import make_inputs, quantize
    t = v.technique
    name = next(iter(t.inputs))
    a = make_inputs({name: t.inputs[name]}, MESH_GRID, 0)[name]
    return np.ascontiguousarray(quantize(a.astype(np.float64), t.inputs[name].format),
                                "<f4").tobytes()


def view_json() -> dict:
    from .geometry import View
    m = View().model_view_proj(VIEW_SIZE)
    return {"size": list(VIEW_SIZE),
            "model_view_proj": [[float(x) for x in row] for row in m],
            "doc": "the pitched and rolled view validation draws the pass with (row-major, "
                   "column vectors: upload its transpose as GLSL's column-major mat4)"}


def _rasters(v: Variant) -> bool:
    return "raster" in v.target.stages


def fragment_file(v: Variant) -> str:
    """The fragment program's pack path: beside the vertex program, the target's fragment
    extension (glsl: ocean/geometry.vert + ocean/geometry.frag)."""
    return f"{v.material}/{v.slot}.{v.target.file_ext_for('raster')}"


def fragment_source(v: Variant) -> str | None:
    if v.stage != "vert" or not _rasters(v):
        return None
    from .render import render_geometry_fragment
    return render_geometry_fragment(v, "raster")


def geometry_json(v: Variant, fragment: str | None) -> dict:
    t = v.technique
    g = t.geometry
    out = {
        "mesh": {"generator": g["mesh"], "input": next(iter(t.inputs)),
                 "doc": MESH_DOCS[g["mesh"]], "file": mesh_file(v),
                 "vertices": list(MESH_GRID)},
        "vertex_layout": [{"attribute": name, "location": n, "binding": n,
                           "format": "float32x4", "offset": 0, "stride": 16, "rate": "vertex"}
                          for n, name in enumerate(t.inputs)],
        "position": g["position"],
    }
    if fragment is None:          # OpenCL: the per-vertex outputs only
        out["rasterization"] = ("none: this target computes the per-vertex outputs (a kernel "
                                "over the vertex buffers); the GL targets draw the pass")
        return out
    out["camera"] = {**CAMERA, "validation_view": view_json()}
    out["stage_interface"] = [{"output": o, "varying": f"sg_v_{o}", "type": "vec4",
                               "interpolation": "smooth"} for o in t.outputs]
    out["fragment"] = {
        "file": fragment_file(v), "entry": "main",
        "sha256": hashlib.sha256(fragment.encode()).hexdigest(),
        "outputs": [{"name": o, "location": n, "format": "rgba32f", "clear": [0, 0, 0, 0],
                     "doc": d.get("doc", "")} for n, (o, d) in enumerate(g["targets"].items())],
    }
    out["pipeline"] = {"topology": g["topology"], "front_face": "ccw", "cull": g["cull"],
                       "depth_test": g["depth_test"], "depth_write": bool(g["depth_write"]),
                       "depth_format": "depth32f", "depth_clear": 1.0, "blend": g["blend"]}
    return out
