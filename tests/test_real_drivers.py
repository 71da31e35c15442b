"""What real drivers need, checked here: a vendor compiler's log reaches the user, and the
tolerance model covers hardware texture filtering (docs/validation.md, "Texture filtering").

NVIDIA's OpenCL compiler rejected every kernel PoCL accepted (variadic macros), and its GPUs
filter with 8-bit sub-texel weights where llvmpipe and PoCL use float weights.
"""
from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from shadergen.testing import every_target, runner_for
from shadergen.catalog import techniques
from shadergen.cli import main
from shadergen.ir import ParamValue
from shadergen.pack import Pack, PackEntry, write_pack
from shadergen.plan import Variant
from shadergen.render import render_variant, technique_text
from shadergen.runners.base import Runner, probe_fractions, subtexel_bits, with_defines
from shadergen.target import targets
from shadergen.validate import EXACT_FILTERING, coarsest, validate_pack

SIZE = (32, 32)
LINEAR = sorted(n for n, t in techniques().items() if t.filters_linearly)


def _entry(technique: str, target: str) -> PackEntry:
    t = techniques()[technique]
    params = {n: ParamValue(n, p.type, p.default, False) for n, p in t.params.items()}
    v = Variant(technique, t.slot, t, targets()[target], params)
    return PackEntry(v, render_variant(v))


def test_subtexel_bits_tells_float_weights_from_quantized_ones():
    f = probe_fractions()
    assert subtexel_bits(f, f.astype(np.float32).astype(np.float64)) is None
    assert subtexel_bits(f, np.round(f * 256) / 256) == 8
    assert subtexel_bits(f, np.floor(f * 16) / 16) == 4
    # off the fractions but on no grid up to 16 bits: quantized, precision unknown (not gated)
    assert subtexel_bits(f, np.clip(f + 0.01 * np.sin(f * 7.3), 0, 1)) == 0


@pytest.mark.parametrize("target", every_target())
def test_the_cpu_backends_filter_with_float_weights(target):
    # why their hardware form is gated at the technique's tolerance (validate._run_backend):
    # llvmpipe and PoCL, the backends here (a GPU quantizes: 8 bits on NVIDIA)
    assert runner_for(target).subtexel_bits() is None


@pytest.mark.parametrize("target", every_target())
def test_a_planted_syntax_error_shows_the_compilers_own_message(tmp_path, target):
    runner_for(target)
    clean = _entry("skin_oily_blinn_phong", target)
    dest = write_pack(Pack("broken", SIZE, [clean]), tmp_path / "broken")
    source = clean.source.replace("sg_out_specular = ", "sg_out_specular = undeclared_name + ", 1)
    (dest / clean.variant.file).write_text(source, encoding="utf-8")
    r = CliRunner().invoke(main, ["validate", str(dest)])
    assert r.exit_code == 1, r.output
    failed = [ln for ln in r.output.splitlines() if ln.startswith("FAILED:")]
    assert failed and "compile failed:" in failed[0]
    # the compiler's own words, naming the identifier, follow on the next lines
    text = r.output[r.output.index("compile failed:"):]
    assert "undeclared_name" in text and "error" in text.lower(), text[:600]
    assert "BUILD_PROGRAM_FAILURE" not in text
    # the whole log goes in the report (JSON and HTML)
    r = CliRunner().invoke(main, ["validate", str(dest), "--report", str(tmp_path / "rep")])
    (b,) = json.loads((tmp_path / "rep" / "report.json").read_text())["cases"][0]["backends"]
    assert b["status"] == "error" and "undeclared_name" in b["log"]
    assert "compiler log" in (tmp_path / "rep" / "report.html").read_text()


@pytest.mark.parametrize("target", every_target())
def test_a_technique_calls_the_linear_filter_exactly_when_it_declares_a_linear_input(target):
    # filters_linearly decides whether validation runs both forms: it must match the code
    for name, t in techniques().items():
        body, functions = technique_text(_entry(name, target).variant)
        assert ("sample_linear(" in body + functions) == t.filters_linearly, name
    assert len(LINEAR) >= 10


def _perturb_hardware(monkeypatch, target, bits):
    """The target's runner's hardware filter made coarse (+2e-2 on every output) and reported
    as `bits` sub-texel bits; its exact form (SG_EXACT_FILTERING) stays as it is."""
    runner = runner_for(target)
    cls = type(runner)
    real_run = cls.run

    def run(self, req):
        out = real_run(self, req)
        if EXACT_FILTERING not in req.defines:
            out = {k: v + np.float32(2e-2) for k, v in out.items()}
        return out
    monkeypatch.setattr(cls, "run", run)
    monkeypatch.setattr(Runner, "subtexel_bits", lambda self, fmt="float32": bits)


@pytest.mark.parametrize("target", every_target())
def test_a_quantizing_device_is_judged_on_the_exact_form_and_its_filter_measured(monkeypatch,
                                                                                 target):
    _perturb_hardware(monkeypatch, target, 8)
    report = validate_pack(Pack("hw", SIZE, [_entry("jitter_disk_blur", target)]), SIZE)
    b = report.cases[0].backends[0]
    assert report.ok and b.status == "ok" and b.subtexel_bits == 8
    assert all(m.ok for m in b.metrics.values())
    hw = b.hardware["blurred"]
    assert not hw.ok and hw.max_abs > 1e-2          # measured and reported, not gated
    assert b.to_json()["hardware_filter"]["gated"] is False


@pytest.mark.parametrize("target", every_target())
def test_a_float_filtering_device_gates_the_hardware_form_too(monkeypatch, target):
    _perturb_hardware(monkeypatch, target, None)
    report = validate_pack(Pack("hw", SIZE, [_entry("jitter_disk_blur", target)]), SIZE)
    b = report.cases[0].backends[0]
    assert not report.ok and b.status == "fail"
    assert any("hardware filter" in f for f in report.failures)


@pytest.mark.parametrize("target", every_target())
def test_the_exact_form_is_what_validation_gates_for_every_linear_technique(target):
    runner_for(target)
    entries = [_entry(n, target) for n in LINEAR]
    for e in entries:
        assert EXACT_FILTERING in e.source     # one file, both forms
    size = tuple(max(SIZE[i], max(techniques()[n].min_size[i] for n in LINEAR))
                 for i in range(2))
    report = validate_pack(Pack("lin", size, entries), size)
    assert report.ok, report.failures
    runner = runner_for(target)
    for c in report.cases:
        b = c.backends[0]
        # the hardware form is gated where the device filters every linear input's format
        # in float (llvmpipe: float textures; its RGBA8 filtering is quantized)
        formats = {i.format for i in techniques()[c.technique].inputs.values()
                   if i.filter == "linear"}
        bits = coarsest(runner.subtexel_bits(f) for f in formats)
        assert b.hardware and b.subtexel_bits == bits, c.technique
        assert b.hardware_gated == (bits is None), c.technique


def test_a_failing_filter_probe_is_that_backends_error_not_a_crash(monkeypatch):
    def broken(self, fmt="float32"):
        raise RuntimeError("driver lost")
    runner_for("glsl")
    monkeypatch.setattr(Runner, "subtexel_bits", broken)
    report = validate_pack(Pack("hw", SIZE, [_entry("jitter_disk_blur", "glsl")]), SIZE)
    (b,) = report.cases[0].backends
    assert not report.ok and b.status == "error" and "driver lost" in b.reason


def test_defines_go_after_version_even_behind_comments():
    src = "// header\n\n  #version 450 core\nvoid main() {}\n"
    out = with_defines(src, [EXACT_FILTERING])
    assert out.index("#version") < out.index(f"#define {EXACT_FILTERING}")
    assert with_defines("kernel void k() {}", ["A"]).startswith("#define A\n")


def test_constructor_rewrite_ignores_parentheses_in_comments():
    cl = targets()["opencl"]
    assert cl.construct_calls("vec3(a, /* ) */ b);") == "((float3)(a, /* ) */ b));"
    assert cl.construct_calls("vec3(a, // (\n b);") == "((float3)(a, // (\n b));"


@pytest.mark.parametrize("target", every_target())
def test_the_strict_check_compiles_the_exact_filtering_form_too(target):
    from shadergen.strict import check_forms, check_source
    from shadergen.testing import not_emitted, strict_or_skip
    if not_emitted("jitter_disk_blur", target):
        pytest.skip(not_emitted("jitter_disk_blur", target))
    e = _entry("jitter_disk_blur", target)
    t, stage = e.variant.target, e.variant.target.stage_for(e.variant.technique.stage)
    broken = e.source.replace(f"#ifdef {EXACT_FILTERING}\n",
                              f"#ifdef {EXACT_FILTERING}\nundeclared_type sg_x;\n", 1)
    assert broken != e.source
    assert strict_or_skip(check_source, t, broken, "hw", stage).ok      # the branch is off
    r = strict_or_skip(check_forms, t, broken, "both", stage, True)
    assert not r.ok and EXACT_FILTERING in r.log


@pytest.mark.parametrize("target", ["glsl", "opencl"])
def test_inputs_are_stored_in_their_format_and_probed_per_format(target):
    """Validation uploads each input in its declared format, as an engine stores it, and
    judges the hardware filter per format: a device may filter RGBA8 and float textures
    differently (llvmpipe weighs RGBA8 in 8 bits, float in float)."""
    runner = runner_for(target)
    codes = np.arange(256, dtype=np.float64) / 255.0
    arr = np.repeat(codes[None, :, None], 4, axis=2).astype(np.float32)
    src_gl = ("#version 450 core\nlayout(binding = 0) uniform sampler2D t;\n"
              "layout(location = 0) out vec4 o;\n"
              "void main() { o = texelFetch(t, ivec2(gl_FragCoord.xy), 0); }\n")
    src_cl = ("__constant sampler_t s = CLK_NORMALIZED_COORDS_FALSE | CLK_ADDRESS_CLAMP_TO_EDGE"
              " | CLK_FILTER_NEAREST;\n__kernel void k(read_only image2d_t t, __global float4 *o,"
              " const int2 size) { int2 p = (int2)(get_global_id(0), get_global_id(1));"
              " o[p.y * size.x + p.x] = read_imagef(t, s, p); }\n")
    from shadergen.runners.base import RunRequest
    from shadergen.inputs import quantize
    for fmt in ("unorm8", "float16", "float32"):
        values = quantize(arr, fmt)                  # what validation uploads: representable
        req = RunRequest(src_gl if target == "glsl" else src_cl, "main" if target == "glsl"
                         else "k", (256, 1), {"t": values}, {"t": "nearest"}, outputs=["o"],
                         formats={"t": fmt})
        out = runner.run(req)["o"]
        # every stored value reads back: floats exactly; a drivers's unorm8 -> float (GL 4.6
        # s2.3.5.1: c / 255) within an ULP of numpy's correctly rounded k / 255
        np.testing.assert_array_max_ulp(out, values, 1 if fmt == "unorm8" else 0)
    assert runner.subtexel_bits("float32") is None
