"""The target layer's data and generation rules: folders, reserved words (checked against the
real compilers), literal spelling, completeness over the catalogue, dialect-only templates."""
from __future__ import annotations

import re
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest

from shadergen.testing import require_runner
from shadergen import parity
from shadergen.catalog import techniques
from shadergen.render import render_source, render_variant, technique_text
from shadergen.strict import ToolMissing, catalog_variants, double_hazards, glslang
from shadergen.target import format_float, targets

TECHS = sorted(techniques())


def test_every_target_folder_declares_what_the_layer_needs():
    assert {"glsl", "glsl_es", "opencl"} <= set(targets())
    for t in targets().values():
        assert t.prelude_path.is_file() and t.entry_path.is_file(), t.name
        assert t.options["precision_spec"] in ("glsl", "opencl"), t.name
        assert t.options["strict"] in ("glslang", "opencl"), t.name
        assert set(t.types) >= {"float", "int", "bool", "vec2", "vec3", "vec4", "color"}
        for stage in t.stages:
            assert t.entry_path_for(stage).is_file(), (t.name, stage)
        words = t.options["reserved"]
        assert len(words) == len(set(words)) and all(re.fullmatch(r"\w+", w) for w in words)
    assert targets()["glsl"].stages == ["frag", "comp"] == targets()["glsl_es"].stages
    with pytest.raises(KeyError):
        targets()["opencl"].entry_path_for("comp")


def test_pack_file_names_do_not_collide_between_targets():
    exts = [t.file_ext for t in targets().values()]
    assert len(exts) == len(set(exts))


def _glsl_accepted(words: list[str], es: bool) -> list[str]:
    """The words glslangValidator accepts as a variable name (one file each, one call)."""
    head = "#version 310 es\nprecision highp float;\n" if es else "#version 450 core\n"
    with tempfile.TemporaryDirectory() as d:
        files = []
        for i, w in enumerate(words):
            f = Path(d) / f"w{i}.frag"
            f.write_text(head + f"void main() {{ float {w} = 1.0; }}\n")
            files.append(str(f))
        out = subprocess.run([glslang(), "-S", "frag", *files], capture_output=True,
                             text=True).stdout
    parts = re.split(r"^(\S+\.frag)$", out, flags=re.M)
    failed = {name for name, log in zip(parts[1::2], parts[2::2]) if "ERROR" in log}
    return [w for w, f in zip(words, files) if f not in failed]


@pytest.mark.parametrize("name", ["glsl", "glsl_es"])
def test_glsl_reserved_words_are_really_rejected(name):
    try:
        glslang()
    except ToolMissing as e:
        pytest.skip(str(e))
    words = targets()[name].options["reserved"]
    assert _glsl_accepted(words + ["sg_not_reserved"], name == "glsl_es") == ["sg_not_reserved"]


# Reserved by OpenCL C 1.2 s6.1.4 (booln, halfn, quad, complex, imaginary) or OpenCL C 2.0
# (uniform, pipe) but accepted as identifiers by PoCL's clang in CL1.2 mode.
CL_SPEC_ONLY = {"uniform", "pipe", "quad", "complex", "imaginary"} | \
    {f"{t}{n}" for t in ("bool", "half", "quad") for n in (2, 3, 4, 8, 16)}


def test_opencl_reserved_words_are_really_rejected():
    """Each word as a program-scope constant on its own line, 15 to a build, plus a control
    name that must compile: every reserved word's line must carry an error."""
    runner = require_runner("opencl")
    from shadergen.runners.base import CompileError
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


@pytest.mark.parametrize("x", [0.0, -0.0, 1.0, 0.1, 1e-7, 3e20, 16777216.0, 1 / 3, -2.5e-38])
def test_format_float_round_trips_through_float32_and_stays_a_float(x):
    s = format_float(x)
    assert "." in s or "e" in s
    assert np.float32(float(s)) == np.float32(x) and str(np.float32(float(s))) == str(np.float32(x))


def test_finish_suffixes_every_float_literal_and_nothing_else():
    cl = targets()["opencl"]
    src = ("float a = 1.0 + .5 + 2. + 1e5 + 3.5e-3 + 7.0f; // 1.0 in a comment\n"
           "vec2 v2 = vec2(0.25); int i = 12; float x1 = a1.5; /* 2.0 */")
    out = cl.finish(src)
    assert out.startswith("float a = 1.0f + .5f + 2.f + 1e5f + 3.5e-3f + 7.0f;")
    assert "// 1.0 in a comment" in out and "/* 2.0 */" in out
    assert "((float2)(0.25f))" in out and "int i = 12;" in out and "v2 =" in out
    assert targets()["glsl"].finish(src) == src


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


@pytest.mark.parametrize("tech", TECHS)
def test_every_technique_renders_for_every_target(tech):
    """The cheap completeness check (MaterialX's): each declared technique has an
    implementation for every target, folded and with uniforms."""
    variants = catalog_variants(techniques()[tech])
    assert {v.target.name for v in variants} == set(targets())
    for v in variants:
        src = render_variant(v)
        assert v.entry in src or v.target.stage != "kernel"      # GLSL's entry is main()
        for o in v.technique.outputs:
            assert f"sg_out_{o}" in src
        if v.target.options["strict"] == "opencl":
            assert double_hazards(src) == [], v.target.name


_COMMENT = re.compile(r"//[^\n]*|/\*.*?\*/", re.S)
_CALL = re.compile(r"\b([A-Za-z_]\w*)\s*\(")
_DEFINED = re.compile(r"\b(?:void|bool|int|float|[bi]?vec[234])\s+([A-Za-z_]\w*)\s*\(")
LANGUAGE = {"if", "for", "while", "return", "switch", "bool", "int", "float", "vec2", "vec3",
            "vec4", "ivec2", "ivec3", "ivec4"}
DIALECT = {b.name for b in parity.BUILTINS} | set(parity.NON_NUMERIC)


def foreign_calls(text: str) -> list[str]:
    """Calls in dialect text that are neither the dialect's, the language's, nor defined in it."""
    text = _COMMENT.sub(" ", text)
    return sorted(set(_CALL.findall(text)) - set(_DEFINED.findall(text)) - LANGUAGE - DIALECT)


def test_the_dialect_scan_flags_target_specific_calls():
    text = ("float f(float x) { return fmod(x, 2.0); }  // texture(t, uv) in a comment\n"
            "vec4 c = texelFetch(t, p, 0) + fetch(t, p) * vec4(f(1.0));")
    assert foreign_calls(text) == ["fmod", "texelFetch"]


@pytest.mark.parametrize("tech", TECHS)
def test_templates_use_only_the_dialect(tech):
    """A call outside the dialect would compile on one target and mean something else (or
    nothing) on another; every dialect builtin is measured by the parity suite."""
    v = catalog_variants(techniques()[tech])[0]
    body, functions = technique_text(v)
    unknown = foreign_calls(functions + "\n" + body)
    assert unknown == [], f"{tech} calls {unknown}: not in the dialect (docs/templates.md)"
    assert "SG_KILL" not in _COMMENT.sub(" ", functions), \
        "SG_KILL in a helper function would only return from the helper on OpenCL"


def test_every_non_numeric_dialect_name_is_executed_by_the_semantics_tests():
    """The parity suite measures the float builtins; the rest of the dialect must each be
    executed on every backend by tests/test_target_semantics.py."""
    text = (Path(__file__).parent / "test_target_semantics.py").read_text(encoding="utf-8")
    missing = [n for n in parity.NON_NUMERIC if not re.search(rf"\b{n}\(", text)]
    assert missing == []
