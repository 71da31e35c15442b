"""Binding reflection of the vulkan target: what entry.j2 / entry_comp.j2 (through
resources.j2) declare, for the manifest (shadergen/bindings.py). A Vulkan host needs this and
the pack's `.spv` files, nothing else:

- Module: the `.spv` beside each source (manifest `binary`), SPIR-V 1.3 for Vulkan 1.1
  (spirv-val --target-env vulkan1.1 passes); its entry point is named after the program
  (`entry_point`, the manifest's `entry`), a fragment or GLCompute shader (`stage`).
- Descriptor set 0: input i is a combined image sampler at binding i, an R32G32B32A32_SFLOAT
  (or any float format holding the input's channels) image with a sampler that clamps to edge
  and filters as `filter` says (nearest, or linear: check
  VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT for the format; lavapipe has it), one mip
  level.
- Uniforms: one std140 block, `SG_Params`, the technique's uniforms by name then `sg_size`
  (the image size in pixels, ivec2), at the offsets listed. When it is at most target.toml
  `push_constant_bytes` (128, Vulkan's guaranteed maxPushConstantsSize) it is a push-constant
  block: one VkPushConstantRange of `size` bytes at offset 0 for the program's stage; else a
  uniform buffer at the binding after the inputs.
- Fragment pass: output i at location i, an R32G32B32A32_SFLOAT colour attachment cleared to
  0 (a discarded pixel reads 0), no blending; drawn as one full-screen triangle of three
  vertices from gl_VertexIndex, no vertex buffer (the pack's sg_fullscreen.vk.vert and its
  sg_fullscreen.spv, entry point main), viewport and scissor the whole image.
- Compute pass: output i is an rgba32f storage image (GENERAL layout, cleared to 0 by the
  host) at the binding after the inputs and the uniform buffer; 8x8 work groups, dispatched
  ceil(sg_size / local_size); invocations past the image store nothing.
- Row order: pixel y 0 (gl_FragCoord.y 0.5, gl_GlobalInvocationID.y 0) is the image's first
  row in memory, and an input's first row in memory is its texel row 0, as on the GL targets:
  the same arrays go in and come out. Only presentation differs: Vulkan's framebuffer origin
  is the upper left, so a Vulkan host that presents an image shows pixel y 0 at the top where
  a GL host shows it at the bottom (`framebuffer_origin`).
"""
from __future__ import annotations

from shadergen import binaries, bindings
from shadergen.targets.glsl.interface import COMPUTE_LOCAL_SIZE

SET = 0


def complete(v, common: dict) -> dict:
    block = bindings.uniform_block(v.target, bindings.uniforms(v))
    textures = len(common["textures"])
    push = block["push_constant"]
    out = dict(common, entry_point=v.entry, framebuffer_origin="upper_left")
    out["binary"] = {"format": "spirv", "spirv_version": "1.3", "target_env": "vulkan1.1"}
    out["textures"] = [{**t, "set": SET, "binding": t["index"],
                        "descriptor": "combined_image_sampler"} for t in common["textures"]]
    out["uniform_block"] = {
        "name": block["name"], "layout": "std140", "size": block["size"],
        "kind": "push_constant" if push else "uniform_buffer",
        **({"offset": 0} if push else {"set": SET, "binding": textures}),
    }
    offsets = {m["name"]: m for m in block["members"]}
    out["uniforms"] = [{**u, "block": block["name"], "offset": offsets[u["name"]]["offset"],
                        "size": offsets[u["name"]]["size"]} for u in common["uniforms"]]
    if v.stage == "comp":
        first = textures + (0 if push else 1)
        out["outputs"] = [{**o, "set": SET, "binding": first + o["index"],
                           "descriptor": "storage_image", "format": "rgba32f"}
                          for o in common["outputs"]]
        out["local_size"] = list(COMPUTE_LOCAL_SIZE)
        out["dispatch"] = "ceil(sg_size / local_size)"
    else:
        out["outputs"] = [{**o, "location": o["index"], "format": "rgba32f"}
                          for o in common["outputs"]]
        path = v.target.vertex_program[0]     # the pack's sg_fullscreen.vk.vert and .spv
        out["draw"] = {"vertex_program": path,
                       "vertex_binary": binaries.support_file(v.target, path),
                       "topology": "triangles", "vertices": 3}
    return out
