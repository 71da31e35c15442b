"""The compute path on the whole catalogue: every technique's body wrapped in the target's
compute entry point validates against its reference, and agrees with the fragment pass, on
every target that has a compute stage (targets/<t>/target.toml [entries])."""
from __future__ import annotations

import dataclasses

import pytest

from shadergen.testing import runner_for, technique_target_cases
from shadergen.catalog import techniques
from shadergen.ir import ParamValue
from shadergen.metrics import compare_pair
from shadergen.pack import Pack, PackEntry
from shadergen.plan import Variant, uniform_name
from shadergen.render import render_source, render_variant, technique_text
from shadergen.runners import runner_paths
from shadergen.targets.glsl.runner import compute_local_size
from shadergen.target import targets
from shadergen.validate import validate_pack

SIZE = (40, 24)       # not a multiple of the 8x8 work group: the guard matters

CASES = technique_target_cases((t, tg) for t in techniques() for tg, target in targets().items()
                               if "comp" in target.stages and target.runner in runner_paths())


def _variant(technique, target) -> Variant:
    t = techniques()[technique]
    params = {n: ParamValue(n, p.type, p.default, p.uniform) for n, p in t.params.items()}
    return Variant("m", t.slot, t, targets()[target], params)


@pytest.mark.parametrize("technique,target", CASES)
def test_compute_pass_validates_and_matches_the_fragment_pass(technique, target):
    runner_for(target)
    v = _variant(technique, target)
    body, functions = technique_text(v)
    src = render_source(v.target, body, v.entry, textures=list(v.technique.inputs),
                        uniforms=[(uniform_name(u.name), u.type) for u in v.uniforms],
                        outputs=list(v.technique.outputs), functions=functions, stage="comp")
    assert compute_local_size(src) is not None
    # the entry says it is a compute pass (a target shipping compiled modules compiles it
    # for the variant's stage)
    vc = dataclasses.replace(v, technique=dataclasses.replace(v.technique, stage="comp"))
    # SIZE, or larger where the technique needs it (the FFT field: 64x64)
    size = tuple(max(a, b) for a, b in zip(SIZE, v.technique.min_size))
    comp = validate_pack(Pack("compute", size, [PackEntry(vc, src)]), size)
    assert comp.ok, comp.failures
    frag = validate_pack(Pack("fragment", size, [PackEntry(v, render_variant(v))]), size)
    a, b = comp.cases[0].backends[0], frag.cases[0].backends[0]
    for o in v.technique.outputs.values():
        m = compare_pair(a.outputs[o.name], b.outputs[o.name], v.technique.tolerance.cross,
                         o.channels)
        assert m.ok, (o.name, m)


def test_a_technique_declared_as_a_compute_pass_runs_as_one_where_the_target_can():
    import dataclasses
    from shadergen.validate import request_for
    t = dataclasses.replace(techniques()["skin_oily_blinn_phong"], stage="comp")
    entries = []
    for name, target in targets().items():
        if target.runner not in runner_paths():
            continue
        params = {n: ParamValue(n, p.type, p.default, p.uniform) for n, p in t.params.items()}
        v = Variant("m", t.slot, t, target, params)
        src = render_variant(v)
        compute = "comp" in target.stages
        assert (compute_local_size(src) is not None) == compute, name
        assert request_for(v, src, {}, SIZE).stage == ("comp" if compute else "")
        entries.append(PackEntry(v, src))
    assert any("comp" in e.variant.target.stages for e in entries)
    for e in entries:
        runner_for(e.variant.target)
    report = validate_pack(Pack("compute", SIZE, entries), SIZE)
    assert report.ok and report.ran == len(entries), report.failures
