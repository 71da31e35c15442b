"""#15, accepted input that does not compile: every value the checker accepts is folded into
source that compiles (water_swamp(density: -0) once wrote `exp(--0.0 * path)`).

For every technique of the catalogue, every number parameter (int, float and the components
of vectors and colours) is set in turn to each edge of what the checker accepts: its range's
ends, -0 where 0 is in range, and a negative number where the range has one. Each such scene
is checked by the DSL, planned, rendered, and its sources compiled by the strict front ends
(glslangValidator for GLSL, clang for OpenCL C) in one batch per target.
"""
from __future__ import annotations

import pytest

from shadergen.catalog import techniques
from shadergen.dsl import check_source
from shadergen.pack import build_pack
from shadergen.plan import make_plan
from shadergen.strict import ToolMissing, check_source as strict_check
from shadergen.target import Target, targets

NUMBER_TYPES = {"int": 1, "float": 1, "vec2": 2, "vec3": 3, "vec4": 4, "color": 3}


def edges(lo: float, hi: float, integer: bool) -> list[str]:
    """DSL spellings of the values at the edges of [lo, hi] (what the checker accepts)."""
    out = {repr(int(lo)) if integer else repr(float(lo)),
           repr(int(hi)) if integer else repr(float(hi))}
    if lo <= 0 <= hi:
        out.add("-0")
    if lo < 0:
        out.add(repr(int(max(lo, -1))) if integer else repr(max(lo, -0.5)))
    return sorted(out)


def cases() -> list[tuple[str, str, str]]:
    """(technique, parameter, DSL value) for every edge of every number parameter."""
    out = []
    for t in techniques().values():
        for p in t.params.values():
            n = NUMBER_TYPES.get(p.type)
            if n is None or p.range is None:
                continue
            for e in edges(*p.range, p.type == "int"):
                out.append((t.name, p.name, e if n == 1 else "(" + ", ".join([e] * n) + ")"))
    return out


def test_the_edges_include_negative_zero_and_negatives():
    # the property is only as good as its cases: -0 and negatives must be among them
    got = cases()
    assert any(c[:2] == ("water_swamp", "density") and c[2] == "-0" for c in got)
    assert any(c[2].startswith("-") and c[2] != "-0" for c in got)
    assert len({c[0] for c in got}) >= 20


def _sources(target: str, only_signed: bool,
             limit: int | None = None) -> list[tuple[str, str, str]]:
    """(label, source, stage) of every edge case that the target emits (only_signed: one
    value spelled with a minus sign per parameter, the family's cause)."""
    out, seen = [], set()
    # water_swamp's density first: the case #15 reported
    for tech, param, value in sorted(cases(), key=lambda c: c[:2] != ("water_swamp", "density")):
        if only_signed and ("-" not in value or (tech, param) in seen):
            continue                      # one signed value a parameter
        if limit is not None and len(seen) >= limit:
            break
        seen.add((tech, param))
        t = techniques()[tech]
        if not targets()[target].emits(tech):
            continue
        scene = (f"material m : {t.models[0]} {{\n  {t.slot} = {tech}({param}: {value})\n}}\n"
                 f"scene s {{ use m targets {target} }}\n")
        prog = check_source(scene, "edge.sg")          # accepted: the premise of the property
        for e in build_pack(make_plan(prog.scenes[0])).entries:
            out.append((f"{tech}({param}: {value})", e.source,
                        e.variant.target.stage_for(e.variant.technique.stage)))
    return out


def _compile_all(target: str, only_signed: bool, limit: int | None = None) -> None:
    t: Target = targets()[target]
    sources = _sources(target, only_signed, limit)
    assert sources
    failed = []
    for label, source, stage in sources:
        try:
            r = strict_check(t, source, label, stage)
        except ToolMissing as e:
            pytest.skip(str(e))
        if not r.ok:
            failed.append(f"{label}: {r.log.strip().splitlines()[:3]}")
    assert not failed, "\n".join(failed[:10])


def test_minus_zero_and_negative_values_compile_in_glsl():
    # the fast form: the reported case and a few parameters that take negatives
    _compile_all("glsl", only_signed=True, limit=8)


@pytest.mark.slow
def test_every_negative_or_minus_zero_value_compiles_in_glsl():
    _compile_all("glsl", only_signed=True)


@pytest.mark.slow
@pytest.mark.parametrize("target", ["glsl", "opencl"])
def test_every_accepted_number_compiles(target):
    _compile_all(target, only_signed=False)


def test_a_negative_literal_is_one_operand():
    t = targets()["glsl"]
    assert t.literal(-0.0, "float") == "(-0.0)"
    assert t.literal(-2, "int") == "(-2)"
    assert t.literal(0.5, "float") == "0.5"          # positive ones keep their spelling
    assert "-(-0.0)" in "-" + t.literal(-0.0, "float")
