"""Binding reflection of the GL targets (glsl; glsl_es inherits it): what entry.j2 and
entry_comp.j2 declare, for the manifest (shadergen/bindings.py).

Every sampler carries `layout(binding = N)` (GLSL 4.50 s4.4.6, GLSL ES 3.10 s4.4.5), N its
input's index, so a host binds input N to texture unit N and sets no sampler uniform. The
technique's uniforms and `sg_size` are loose uniforms of the default block, set by name.
A fragment pass writes output N to colour attachment N; a compute pass stores output N to
image unit N (rgba32f) and runs in 8x8 work groups. A geometry pass's vertex program
(entry_vert.j2) takes input N as vertex attribute location N (vec4) and writes output <o> to
the varying sg_v_<o>; gl_Position comes from the mat4 uniform sg_model_view_proj (docs/geometry.md).
"""
from __future__ import annotations

# entry_comp.j2's layout(local_size_x = 8, local_size_y = 8) in;
COMPUTE_LOCAL_SIZE = (8, 8, 1)


def complete(v, common: dict) -> dict:
    out = dict(common)
    out["textures"] = [{**t, "unit": t["index"]} for t in common["textures"]]
    out["uniforms"] = [{**u, "block": "default"} for u in common["uniforms"]]
    if v.stage == "vert":
        out["attributes"] = [{"name": t["name"], "location": t["index"], "type": "vec4",
                              "format": "float32x4"} for t in common["textures"]]
        out["textures"] = []                 # a vertex program samples nothing
        out["uniforms"] = [u if u["name"] != "sg_size" else {**u, "name": "sg_grid"}
                           for u in out["uniforms"]]          # the mesh's vertex grid
        out["uniforms"].append({"name": "sg_model_view_proj", "type": "mat4", "block": "default"})
        out["outputs"] = [{**o, "varying": f"sg_v_{o['name']}", "type": "vec4",
                           "transform_feedback": o["index"]} for o in common["outputs"]]
        return out
    if v.stage == "comp":
        out["outputs"] = [{**o, "image_unit": o["index"], "format": "rgba32f"}
                          for o in common["outputs"]]
        out["local_size"] = list(COMPUTE_LOCAL_SIZE)
        out["dispatch"] = "ceil(sg_size / local_size)"
    else:
        out["outputs"] = [{**o, "location": o["index"]} for o in common["outputs"]]
        # one triangle from gl_VertexID (the target's [vertex] program), no vertex buffer
        out["draw"] = {"vertex_program": v.target.vertex_program[0], "topology": "triangles",
                       "vertices": 3}
    return out
