"""Binding reflection: what a host must bind to run one generated program, as data.

The manifest's `interface` of each program comes from here, so an engine reads its texture
bindings, uniform names / types / std140 offsets, output locations and (OpenCL) kernel
argument order from the pack instead of from the sources. The parts every target shares
(textures in declared order, uniforms sorted by name then `sg_size`, outputs in declared
order) are computed once here; what a target's entry templates make of them (GL texture
units, OpenCL argument order, Vulkan sets) is its `interface.py`, which must say exactly what
its `entry*.j2` declare (tests/test_bindings.py checks the two against each other).
"""
from __future__ import annotations

import importlib

from .plan import Variant, uniform_name

# The image size every entry point takes (pixels; the pyramid and every uv computation
# read it). A host that leaves it unset gets wrong images, not an error: it is listed.
SIZE_UNIFORM = ("sg_size", "ivec2")

# std140 (GLSL 4.50 s7.6.2.2, rules 1-3): base alignment and size in bytes.
_STD140 = {"float": (4, 4), "int": (4, 4), "bool": (4, 4), "uint": (4, 4),
           "vec2": (8, 8), "ivec2": (8, 8), "vec3": (16, 12), "ivec3": (16, 12),
           "vec4": (16, 16), "ivec4": (16, 16)}
# parameter type -> the GLSL type a uniform of it is (catalog.PARAM_COMPONENTS' names)
_GLSL_TYPE = {"color": "vec3"}


def glsl_type(param_type: str) -> str:
    return _GLSL_TYPE.get(param_type, param_type)


def std140(members: list[tuple[str, str]]) -> tuple[list[dict], int]:
    """Offsets and sizes of `members` ((name, GLSL type), in order) in a std140 block, and the
    block's size (a multiple of 16: a structure's base alignment is vec4's)."""
    out, offset = [], 0
    for name, type_ in members:
        align, size = _STD140[type_]
        offset = -(-offset // align) * align
        out.append({"name": name, "type": type_, "offset": offset, "size": size})
        offset += size
    return out, -(-offset // 16) * 16


def uniform_block(t, members: list[tuple[str, str]]) -> dict:
    """The std140 block of `members` ((name, GLSL type): uniforms(v)'s) for a target that
    declares its uniforms as one block (Vulkan): members with offsets, size in bytes, and
    whether it goes in push constants (size within target.toml `push_constant_bytes`; 0 or
    absent: never). The entry templates get it as `uniform_block`; interface.py reads it."""
    laid, size = std140(members)
    return {"name": "SG_Params", "members": laid, "size": size,
            "push_constant": size <= t.options.get("push_constant_bytes", 0)}


def uniforms(v: Variant) -> list[tuple[str, str]]:
    """(name, GLSL type) of every run-time value the program takes, in the order the entry
    templates declare them: the technique's uniforms by name, then the image size."""
    return [(uniform_name(p.name), glsl_type(p.type)) for p in v.uniforms] + [SIZE_UNIFORM]


def textures(v: Variant) -> list[dict]:
    """The inputs in declared order (the order every entry template declares them), with what
    a host needs to create and sample each."""
    return [{"name": i.name, "index": n, "channels": i.channels, "format": i.format,
             "filter": i.filter, "scale": i.scale, "address": "clamp_to_edge"}
            for n, i in enumerate(v.technique.inputs.values())]


def outputs(v: Variant) -> list[dict]:
    """The outputs in declared order: colour attachment / image / buffer `index`."""
    return [{"name": o, "index": n, "channels": 4}
            for n, o in enumerate(v.technique.outputs)]


def interface(v: Variant) -> dict:
    """The program's binding reflection: the shared parts, completed by the target's own
    `interface.py` (`complete(variant, common) -> dict`)."""
    common = {"stage": v.stage, "entry": v.entry, "textures": textures(v),
              "uniforms": [{"name": n, "type": t} for n, t in uniforms(v)],
              "outputs": outputs(v)}
    module = v.target.module("interface")
    if module is None:
        return common
    return importlib.import_module(module).complete(v, common)
