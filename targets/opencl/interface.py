"""Binding reflection of the OpenCL target: entry.j2's kernel arguments, in order, for the
manifest (shadergen/bindings.py).

The kernel takes each input as a read_only image2d_t (declared order), each uniform by
value (sorted by name), each output as a __global float4 * buffer of width * height pixels
(row y at y * width), then `const int2 sg_size`; the global size is (width, height), the
local size the implementation's choice (NULL). The kernel declares its own samplers (clamp to
edge; nearest or linear per input), so a host passes images only.
"""
from __future__ import annotations

from shadergen.plan import uniform_name

def complete(v, common: dict) -> dict:
    if v.stage == "vert":
        return _vertex(v, common)
    args = [{"name": t["name"], "kind": "image2d_t", "access": "read_only", "texture": t["index"]}
            for t in common["textures"]]
    args = _indexed(args + _values_and_outputs(v, common))
    # the options validation builds it with (target.toml build_options): OpenCL C 1.2
    return {**common, "kernel_args": args, "global_size": "sg_size", "local_size": None,
            "build_options": list(v.target.options.get("build_options", []))}


def _values_and_outputs(v, common: dict) -> list:
    """The arguments after the inputs, in every kernel: the uniforms, the output buffers, sg_size."""
    return ([{"name": uniform_name(p.name), "kind": "value", "type": v.target.types[p.type]}
             for p in v.uniforms] +
            [{"name": f"sg_buf_{o['name']}", "kind": "buffer", "type": "float4",
              "output": o["index"]} for o in common["outputs"]] +
            [{"name": "sg_size", "kind": "value", "type": "int2"}])


def _indexed(args: list) -> list:
    for i, a in enumerate(args):
        a["index"] = i
    return args


def _vertex(v, common: dict) -> dict:
    """entry_vert.j2's kernel: each input a __global const float4 * vertex buffer (vertex i
    at i), then the uniforms, the output buffers, sg_size = the mesh's vertex grid; the global
    size is sg_size.x * sg_size.y, one work item per vertex."""
    args = [{"name": t["name"], "kind": "buffer", "type": "float4", "access": "read_only",
             "attribute": t["index"]} for t in common["textures"]]
    args = _indexed(args + _values_and_outputs(v, common))
    out = {**common, "textures": []}       # a vertex kernel reads buffers, no image
    out["attributes"] = [{"name": t["name"], "location": t["index"], "type": "float4",
                          "format": "float32x4"} for t in common["textures"]]
    return {**out, "kernel_args": args, "global_size": "sg_size.x * sg_size.y",
            "local_size": None, "build_options": list(v.target.options.get("build_options", []))}
