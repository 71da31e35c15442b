"""The glsl target's own rules: its declaration, its reserved words (rejected by the real
compiler, for it and every target deriving from it), what its strict check rejects, and the
dialect's meaning where only GLSL can show it (hardware derivatives)."""
from __future__ import annotations

import re
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest

from shadergen.render import render_source
from shadergen.strict import ToolMissing
from shadergen.target import targets
from shadergen.targets.glsl.strict import glslang
from shadergen.testing import planted_strict_failure, run_body

# glsl and every target deriving from it: they share its reserved words and its checker
LINEAGE = [n for n, t in sorted(targets().items())
           if targets()["glsl"].folder in t.lineage]


def test_the_glsl_target_has_a_fragment_and_a_compute_entry():
    t = targets()["glsl"]
    assert t.inherit is None and t.lineage == (t.folder,)
    # raster, vert: a geometry pass's fragment and vertex programs (docs/geometry.md)
    assert t.stages == ["frag", "comp", "raster", "vert"] and t.stage_for("comp") == "comp"
    assert t.options["precision_spec"] == "glsl" and t.runner == "glsl"
    assert "local_size_x" in render_source(t, "", "e", stage="comp")
    assert render_source(t, "", "e").startswith("#version 450 core\n")


def _accepted(t, words: list[str]) -> list[str]:
    """The words glslangValidator accepts as a variable name in t's generated fragment
    source (one file each, one call)."""
    with tempfile.TemporaryDirectory() as d:
        files = []
        for i, w in enumerate(words):
            f = Path(d) / f"w{i}.frag"
            f.write_text(render_source(t, f"float {w} = 1.0;", "e", outputs=["out"]))
            files.append(str(f))
        out = subprocess.run([glslang(), *t.options["glslang"]["frag"], *files],
                             capture_output=True, text=True).stdout
    parts = re.split(r"^(\S+\.frag)$", out, flags=re.M)
    # a file's own errors; producing SPIR-V (vulkan) links the files, and the link error
    # ("multiple entry points") says nothing about a word
    failed = {name for name, log in zip(parts[1::2], parts[2::2])
              if re.search(r"^ERROR: (?!Linking)", log, re.M)}
    return [w for w, f in zip(words, files) if f not in failed]


@pytest.mark.parametrize("name", LINEAGE)
def test_reserved_words_are_really_rejected(name):
    try:
        glslang()
    except ToolMissing as e:
        pytest.skip(str(e))
    t = targets()[name]
    assert t.options["reserved"][:len(targets()["glsl"].options["reserved"])] == \
        targets()["glsl"].options["reserved"]              # derived targets add to the list
    words = t.options["reserved"]
    assert _accepted(t, words + ["sg_not_reserved"]) == ["sg_not_reserved"]


def test_reserved_name_patterns_are_gl_and_double_underscore():
    from shadergen.dsl.reserved import name_problem
    for name in ("gl_Thing", "a__b", "__x"):
        assert "reserved in target glsl" in name_problem(name)[0], name
    assert name_problem("g_l") is None


def test_glsl_rejects_a_vector_condition_in_the_ternary():
    # C allows `vec ? a : b` (per component); GLSL does not: the dialect uses select().
    planted_strict_failure("glsl", "vec4 a = fetch(tex, sg_pixel);\n"
                                   "sg_out_out = lessThan(a, vec4(0.5)) ? a : vec4(1.0);")


def test_finish_leaves_glsl_source_alone():
    src = ("float a = 1.0 + .5 + 2. + 1e5 + 3.5e-3 + 7.0f; // 1.0 in a comment\n"
           "vec2 v2 = vec2(0.25); int i = 12; float x1 = a1.5; /* 2.0 */")
    assert targets()["glsl"].finish(src) == src


def test_ddx_equals_glsl_hardware_derivative_in_fragment_shaders():
    # GLSL 4.50 only: dFdxFine exists in fragment shaders (ES 3.1 has no Fine variant).
    rng = np.random.default_rng(5)
    tex = rng.uniform(-1, 1, (6, 8, 4)).astype(np.float32)
    body = ("vec4 v = fetch(t, sg_pixel);\n"
            "sg_out_r = vec4(ddx(t, sg_pixel).x - dFdxFine(v.x), "
            "ddy(t, sg_pixel).x - dFdyFine(v.x), dFdxFine(v.x), 0.0);")
    r = run_body("glsl", body, {"t": tex})
    assert np.abs(r[..., 2]).max() > 0.1              # the derivative is really there
    assert np.array_equal(r[..., :2], np.zeros_like(r[..., :2]))
