"""The opencl target's own rules: its declaration, its reserved words (rejected by the real
compiler), the rewrites OpenCL C needs (literal suffixes, constructors as casts), the strict
check's double-arithmetic scan and -Werror, its [rename] table checked by the parity suite,
and the deviation of its runtime that precision.py records."""
from __future__ import annotations

import dataclasses
import re

import pytest

from shadergen import parity
from shadergen.catalog import techniques
from shadergen.render import render_source, render_variant
from shadergen.runners.base import CompileError
from shadergen.strict import catalog_variants, check_source
from shadergen.target import targets
from shadergen.targets.opencl.strict import double_hazards
from shadergen.testing import planted_strict_failure, runner_for, strict_or_skip


def test_the_opencl_target_has_one_kernel_stage():
    t = targets()["opencl"]
    assert t.inherit is None and t.stages == ["kernel", "vert"]
    assert t.stage_for("comp") == "kernel"
    with pytest.raises(KeyError):
        t.entry_path_for("comp")
    assert t.options["precision_spec"] == "opencl" and t.runner == "opencl"


# Reserved by OpenCL C 1.2 s6.1.4 (booln, halfn, quad, complex, imaginary, floatnxm,
# doublenxm) or OpenCL C 2.0 (uniform, pipe) but accepted as identifiers by PoCL's clang in
# CL1.2 mode.
CL_SPEC_ONLY = {"uniform", "pipe", "quad", "complex", "imaginary"} | \
    {f"{t}{n}" for t in ("bool", "half", "quad") for n in (2, 3, 4, 8, 16)} | \
    {f"{t}{n}x{n}" for t in ("float", "double") for n in (2, 3, 4)}


def test_reserved_words_are_really_rejected():
    """Each word as a program-scope constant on its own line, 15 to a build, plus a control
    name that must compile: every reserved word's line must carry an error."""
    runner = runner_for("opencl")
    reserved = targets()["opencl"].options["reserved"]
    assert CL_SPEC_ONLY <= set(reserved)
    words = [w for w in reserved if w not in CL_SPEC_ONLY]
    accepted = []
    for i in range(0, len(words), 15):
        chunk = words[i:i + 15] + ["sg_not_reserved"]
        src = "".join(f"__constant float {w} = 1.0f;\n" for w in chunk) + \
            "__kernel void k(__global float *o) { o[0] = 1.0f; }\n"
        try:
            runner.build(src, ["-cl-std=CL1.2", "-Werror"])
            lines = set()
        except CompileError as e:
            lines = {int(n) for n in re.findall(r"\.cl:(\d+):\d+", str(e))}
        accepted += [w for n, w in enumerate(chunk, 1) if n not in lines]
    assert accepted == ["sg_not_reserved"] * len(range(0, len(words), 15))


def test_reserved_name_pattern_is_c_s():
    from shadergen.dsl.reserved import name_problem
    assert "reserved in target opencl" in name_problem("_Cap")[0]
    assert name_problem("_lower") is None


def test_finish_suffixes_every_float_literal_and_nothing_else():
    cl = targets()["opencl"]
    src = ("float a = 1.0 + .5 + 2. + 1e5 + 3.5e-3 + 7.0f; // 1.0 in a comment\n"
           "vec2 v2 = vec2(0.25); int i = 12; float x1 = a1.5; /* 2.0 */")
    out = cl.finish(src)
    assert out.startswith("float a = 1.0f + .5f + 2.f + 1e5f + 3.5e-3f + 7.0f;")
    assert "// 1.0 in a comment" in out and "/* 2.0 */" in out
    assert "((float2)(0.25f))" in out and "int i = 12;" in out and "v2 =" in out


def test_opencl_constructors_become_casts_without_variadic_macros():
    # OpenCL C 1.2 s6.9 has no variadic macros (NVIDIA's compiler rejects them), so every
    # constructor call is rewritten, nested ones and their arguments' calls included
    cl = targets()["opencl"]
    src = ("vec3 n = vec3(vec2(f(a, b), 1.0f), float(i)); // vec4(x) stays in comments\n"
           "vec2 to = to_vec2(p); float sg_float2x = myvec3(q); ivec2 p = ivec2(int(u), 0);")
    out = cl.construct_calls(src)
    assert out.startswith("vec3 n = ((float3)(((float2)(f(a, b), 1.0f)), ((float)(i))));")
    assert "// vec4(x) stays in comments" in out
    assert "to_vec2(p)" in out and "myvec3(q)" in out
    assert "((int2)(((int)(u)), 0))" in out
    assert "#define vec" not in render_source(cl, "sg_out_out = vec4(1.0f);", "e",
                                              outputs=["out"])


def test_double_hazards_finds_what_the_compiler_accepts_silently():
    assert double_hazards("float a = b * 2.0f; // 3.0 and double in a comment") == []
    found = double_hazards("float a = b * 2.0;\ndouble d = 1.0f;\n#pragma OPENCL EXTENSION cl_khr_fp64 : enable\n"
                           "float e = 1e3;")
    assert len(found) == 4 and "line 1" in found[0] and "line 4" in found[-1]


@pytest.mark.parametrize("tech", sorted(techniques()))
def test_no_technique_leaves_a_double_hazard(tech):
    """The cheap half of the strict check, without its tools: every generated kernel."""
    for v in catalog_variants(techniques()[tech]):
        if v.target.name == "opencl":
            assert double_hazards(render_variant(v)) == [], v.technique.name


def test_opencl_rejects_double_arithmetic_the_compiler_would_accept():
    # finish() suffixes literals, so plant a `double` type and a literal it cannot see
    assert "double" in planted_strict_failure("opencl",
                                              "double d = 2.0f;\nsg_out_out = vec4((float)d);")
    t = targets()["opencl"]
    src = render_source(t, "sg_out_out = vec4(1.0f);", "e", outputs=["out"]) \
        .replace("((float4)(1.0f))", "((float4)(1.0))")
    r = strict_or_skip(check_source, t, src, "planted")
    assert not r.ok and "unsuffixed literal `1.0`" in r.log


def test_opencl_warnings_are_errors():
    log = planted_strict_failure("opencl",
                                 "int unused_but_truncated = 1.5f;\nsg_out_out = vec4(0.0);")
    assert "error" in log.lower()


@pytest.mark.parametrize("rename,builtin", [({"mod": "fmod"}, "mod"),          # truncated
                                            ({"atan2": "atan2pi"}, "atan2"),   # in half-turns
                                            ({"inversesqrt": "sqrt"}, "inversesqrt")])
def test_the_suite_catches_a_wrong_mapping(rename, builtin):
    runner_for("opencl")
    cl = targets()["opencl"]
    planted = dataclasses.replace(cl, rename={**cl.rename, **rename})
    rows, _ = parity.run_suite(["opencl"], [builtin], override={"opencl": planted})
    bad = parity.violations(rows)
    assert len(bad) == 1 and bad[0].startswith(f"{builtin} on opencl"), bad


def test_an_explanation_covers_only_the_form_it_names():
    row = parity.Row(parity.BY_NAME["sin"], n=1, max_ulp={"opencl": 1e9}, over={"opencl": 2},
                     worst={"opencl": (0.0, 0.0, 0.0, 1.0, 0.0)},
                     over_by_form={"opencl": {"vec4": 1, "scalar": 0}})
    assert parity.status(row, "opencl") == "explained"
    row.over_by_form["opencl"]["scalar"] = 1          # PoCL's note is about vec4 calls only
    assert parity.status(row, "opencl") == "VIOLATION"
    assert parity.violations([row])[0].startswith("sin on opencl")
