"""The manifest's binding reflection of the vulkan target (interface.py) says exactly what the
compiled modules declare: read back from each module by spirv-dis (SPIR-V Tools, a reader
independent of this target's own spirv.py, which the runner binds with and is held to the
same facts here), for every technique as a scene ships it; its compute form and its
uniform-buffer form for a few techniques (all of them: the slow test)."""
from __future__ import annotations

import dataclasses
import re
import shutil
import subprocess

import pytest

from shadergen import bindings
from shadergen.binaries import compile_source
from shadergen.catalog import techniques
from shadergen.render import render_variant
from shadergen.strict import catalog_variants
from shadergen.target import targets
from shadergen.targets.vulkan.spirv import reflect

MODELS = {"Fragment": "frag", "GLCompute": "comp"}


def disassembled(module: bytes) -> dict:
    """What the module declares, read from `spirv-dis --raw-id` text."""
    tool = shutil.which("spirv-dis")
    if not tool:
        pytest.skip("skipped: spirv-dis is not installed (apt install spirv-tools)")
    text = subprocess.run([tool, "--raw-id", "-"], input=module, capture_output=True,
                          check=True).stdout.decode()
    names, members, deco, offsets, pointers, variables = {}, {}, {}, {}, {}, {}
    entry = local = None
    for line in text.splitlines():
        w = line.split()
        if not w:
            continue
        if w[0] == "OpName":
            names[w[1]] = re.search(r'"(.*)"', line).group(1)
        elif w[0] == "OpMemberName":
            members.setdefault(w[1], {})[int(w[2])] = re.search(r'"(.*)"', line).group(1)
        elif w[0] == "OpDecorate" and len(w) > 3 and w[3].isdigit():
            deco.setdefault(w[1], {})[w[2]] = int(w[3])
        elif w[0] == "OpMemberDecorate" and w[3] == "Offset":
            offsets.setdefault(w[1], {})[int(w[2])] = int(w[4])
        elif w[0] == "OpEntryPoint":
            entry = (MODELS[w[1]], re.search(r'"(.*)"', line).group(1))
        elif w[0] == "OpExecutionMode" and w[2] == "LocalSize":
            local = [int(x) for x in w[3:6]]
        elif len(w) > 2 and w[2] == "OpTypePointer":
            pointers[w[0]] = (w[3], w[4])
        elif len(w) > 2 and w[2] == "OpVariable":
            variables[w[0]] = w[3]
    by_name = {}
    block = None
    for vid, ptr in variables.items():
        storage, pointee = pointers[ptr]
        if names.get(pointee) == "SG_Params":
            block = {"storage": storage, **deco.get(vid, {}),
                     "members": {members[pointee][i]: off
                                 for i, off in offsets[pointee].items()}}
        else:
            by_name[names.get(vid, vid)] = {"storage": storage, **deco.get(vid, {})}
    return {"entry": entry, "local_size": local, "variables": by_name, "block": block}


def assert_matches(v, module: bytes) -> None:
    want = bindings.interface(v)
    got = disassembled(module)
    assert got["entry"] == (v.stage, want["entry_point"])
    for t in want["textures"]:
        var = got["variables"][t["name"]]
        assert (var["storage"], var["DescriptorSet"], var["Binding"]) == \
            ("UniformConstant", t["set"], t["binding"]), t["name"]
    ub, block = want["uniform_block"], got["block"]
    if ub["kind"] == "push_constant":
        assert block["storage"] == "PushConstant" and "Binding" not in block
    else:
        assert (block["storage"], block["DescriptorSet"], block["Binding"]) == \
            ("Uniform", ub["set"], ub["binding"])
    assert block["members"] == {u["name"]: u["offset"] for u in want["uniforms"]}
    assert ub["size"] >= max(u["offset"] + u["size"] for u in want["uniforms"])
    for o in want["outputs"]:
        if v.stage == "comp":
            var = got["variables"][f"sg_img_{o['name']}"]
            assert (var["storage"], var["DescriptorSet"], var["Binding"]) == \
                ("UniformConstant", o["set"], o["binding"])
        else:
            var = got["variables"][f"sg_frag_{o['name']}"]
            assert (var["storage"], var["Location"]) == ("Output", o["location"])
    if v.stage == "comp":
        assert got["local_size"] == want["local_size"]
    # the runner's own reader (spirv.py) sees the same
    r = reflect(module)
    assert r["entry"] == want["entry_point"] and r["stage"] == v.stage
    assert {t["name"]: t["binding"] for t in want["textures"]} == \
        {n: x["binding"] for n, x in r["resources"].items() if not n.startswith("sg_img_")}
    assert r["block"]["members"] == block["members"]
    assert r["block"]["kind"] == ub["kind"]


def _module(v) -> bytes:
    return compile_source(v.target, render_variant(v), v.stage, v.entry)


def _vulkan_variants(name: str):
    return [v for v in catalog_variants(techniques()[name]) if v.target.name == "vulkan"]


@pytest.mark.parametrize("name", sorted(techniques()))
def test_reflection_matches_the_module_of_every_technique(name):
    for v in _vulkan_variants(name):
        assert_matches(v, _module(v))


def _forms(v, compute: bool, buffer: bool):
    """v as a compute pass and/or with its uniforms in a uniform buffer (no push constants)."""
    t = v.target
    if buffer:
        t = dataclasses.replace(t, options={**t.options, "push_constant_bytes": 0})
    tech = dataclasses.replace(v.technique, stage="comp") if compute else v.technique
    return dataclasses.replace(v, target=t, technique=tech)


# the most inputs, the most uniforms, several outputs
SAMPLE = ["reflection_dual_paraboloid", "water_surface", "semi_layers_resolve"]


@pytest.mark.parametrize("compute,buffer", [(True, False), (False, True), (True, True)],
                         ids=["comp", "ubo", "comp-ubo"])
@pytest.mark.parametrize("name", SAMPLE)
def test_reflection_matches_compute_and_uniform_buffer_forms(name, compute, buffer):
    for v in _vulkan_variants(name):
        w = _forms(v, compute, buffer)
        assert_matches(w, _module(w))


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(techniques()))
def test_reflection_matches_every_form_of_every_technique(name):
    for v in _vulkan_variants(name):
        for compute, buffer in [(True, False), (False, True), (True, True)]:
            w = _forms(v, compute, buffer)
            assert_matches(w, _module(w))
