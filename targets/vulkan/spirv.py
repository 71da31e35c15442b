"""What a SPIR-V module declares, read from its words (SPIR-V 1.3 s2.3-2.4, s3): entry point,
execution model and work-group size, and every resource a host binds, by debug name.

The runner binds what the shipped module declares (so it runs the bytes as they are), and
the reflection test holds interface.py (the manifest) to the same facts. Only the handful of
instructions that declare interfaces are decoded; glslang keeps the OpName debug names the
names come from (a module stripped of them cannot be bound by name).
"""
from __future__ import annotations

import struct

MAGIC = 0x07230203
# opcodes (SPIR-V s3.32)
_OP = {"Name": 5, "MemberName": 6, "EntryPoint": 15, "ExecutionMode": 16, "TypeInt": 21,
       "TypeFloat": 22, "TypeVector": 23, "TypeImage": 25, "TypeSampledImage": 27,
       "TypeStruct": 30, "TypePointer": 32, "TypeBool": 20, "Variable": 59, "Decorate": 71,
       "MemberDecorate": 72, "SpecConstantTrue": 48, "SpecConstantFalse": 49,
       "SpecConstant": 50}
# decorations (s3.20), storage classes (s3.7), execution models (s3.3) and modes (s3.6)
_SPEC_ID, _BLOCK, _LOCATION, _BINDING, _SET, _OFFSET = 1, 2, 30, 33, 34, 35
STORAGE = {0: "uniform_constant", 1: "input", 2: "uniform", 3: "output", 9: "push_constant",
           12: "storage_buffer"}
MODELS = {0: "vert", 4: "frag", 5: "comp"}
_LOCAL_SIZE = 17


def _string(words: list[int]) -> str:
    raw = b"".join(struct.pack("<I", w) for w in words)
    return raw.split(b"\0", 1)[0].decode("utf-8")


def reflect(module: bytes) -> dict:
    """{"entry", "stage", "local_size" (compute), "resources": {name: {"kind", "set",
    "binding"}}, "block": the uniform block or None ({"name", "kind": "push_constant" |
    "uniform_buffer", "set", "binding", "members": {name: offset}}), "outputs": {name:
    location}, "spec_constants": {name: id}}. Raises ValueError for what is not SPIR-V."""
    if len(module) % 4 or len(module) < 20:
        raise ValueError("not a SPIR-V module (length)")
    words = list(struct.unpack(f"<{len(module) // 4}I", module))
    if words[0] != MAGIC:
        raise ValueError("not a SPIR-V module (magic number)")
    names, members, deco, member_deco, types, variables = {}, {}, {}, {}, {}, {}
    entry = stage = local = None
    spec = {}
    i = 5
    while i < len(words):
        count, op = words[i] >> 16, words[i] & 0xFFFF
        if count == 0:
            raise ValueError(f"malformed SPIR-V instruction at word {i}")
        args = words[i + 1:i + count]
        if op == _OP["Name"]:
            names[args[0]] = _string(args[1:])
        elif op == _OP["MemberName"]:
            members.setdefault(args[0], {})[args[1]] = _string(args[2:])
        elif op == _OP["EntryPoint"]:
            stage, entry = MODELS.get(args[0], str(args[0])), _string(args[2:])
        elif op == _OP["ExecutionMode"] and args[1] == _LOCAL_SIZE:
            local = tuple(args[2:5])
        elif op == _OP["Decorate"]:
            deco.setdefault(args[0], {})[args[1]] = args[2] if len(args) > 2 else True
        elif op == _OP["MemberDecorate"]:
            member_deco.setdefault(args[0], {}).setdefault(args[1], {})[args[2]] = \
                args[3] if len(args) > 3 else True
        elif op == _OP["TypeImage"]:
            types[args[0]] = ("image", args[6])           # Sampled: 1 sampled, 2 storage
        elif op == _OP["TypeSampledImage"]:
            types[args[0]] = ("sampled_image",)
        elif op == _OP["TypeStruct"]:
            types[args[0]] = ("struct",)
        elif op == _OP["TypePointer"]:
            types[args[0]] = ("pointer", args[1], args[2])
        elif op == _OP["Variable"]:
            variables[args[1]] = (args[0], args[2])
        elif op in (_OP["SpecConstantTrue"], _OP["SpecConstantFalse"], _OP["SpecConstant"]):
            spec[args[1]] = True
        i += count
    out = {"entry": entry, "stage": stage, "local_size": local, "resources": {},
           "block": None, "outputs": {}, "spec_constants": {}}
    for sid in spec:
        if _SPEC_ID in deco.get(sid, {}):
            out["spec_constants"][names.get(sid, "")] = deco[sid][_SPEC_ID]
    for vid, (ptr, storage) in variables.items():
        d = deco.get(vid, {})
        pointee = types.get(ptr, (None, None, None))[2]
        kind = types.get(pointee, (None,))
        sc = STORAGE.get(storage)
        if sc == "output":
            out["outputs"][names.get(vid, "")] = d.get(_LOCATION)
        elif sc == "uniform_constant" and kind[0] in ("sampled_image", "image"):
            out["resources"][names.get(vid, "")] = {
                "kind": "combined_image_sampler" if kind[0] == "sampled_image" else
                "storage_image" if kind[1] == 2 else "sampled_image",
                "set": d.get(_SET), "binding": d.get(_BINDING)}
        elif sc in ("push_constant", "uniform") and kind[0] == "struct":
            offsets = {members.get(pointee, {}).get(m, str(m)): md.get(_OFFSET)
                       for m, md in sorted(member_deco.get(pointee, {}).items())}
            out["block"] = {"name": names.get(pointee, ""),
                            "kind": "push_constant" if sc == "push_constant" else
                            "uniform_buffer", "set": d.get(_SET), "binding": d.get(_BINDING),
                            "members": offsets}
    return out
