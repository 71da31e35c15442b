"""The vulkan runner: fragment and compute passes through the Vulkan API follow the runner
conventions (row 0 = pixel y 0, texel centres, clamp to edge, bilinear), run the module they
are given rather than their source, and take uniforms in push constants or a uniform
buffer as the module declares."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen.binaries import compile_source
from shadergen.catalog import techniques
from shadergen.inputs import make_inputs
from shadergen.render import render_source, technique_text
from shadergen.runners.base import PROBE_N, CompileError, RunRequest, probe_fractions
from shadergen.strict import default_variant
from shadergen.target import targets
from shadergen.testing import assert_conventions, convention_request, runner_for

DECLS = """#version 450 core
layout(set = 0, binding = 0) uniform sampler2D inp;
layout(set = 0, binding = 1) uniform sampler2D lin;
layout(push_constant, std140) uniform SG_Params {
    layout(offset = 0) float u_gain;
    layout(offset = 8) ivec2 sg_size;
};
"""
PROBE = """
    vec2 uv = (vec2(p) + vec2(1.0, 0.5)) / vec2(sg_size);
    A(texelFetch(inp, p, 0) * u_gain);
    B(textureLod(lin, uv, 0.0));
    C(vec4(texelFetch(inp, clamp(p + ivec2(3, 0), ivec2(0), sg_size - 1), 0).x,
           float(p.x), float(p.y), 1.0));
"""
FRAG = DECLS + """layout(location = 0) out vec4 sg_frag_a;
layout(location = 1) out vec4 sg_frag_b;
layout(location = 2) out vec4 sg_frag_c;
#define A(v) sg_frag_a = (v)
#define B(v) sg_frag_b = (v)
#define C(v) sg_frag_c = (v)
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);""" + PROBE + "}\n"
COMP = DECLS + """layout(local_size_x = 8, local_size_y = 4) in;
layout(set = 0, binding = 2, rgba32f) writeonly uniform image2D sg_img_a;
layout(set = 0, binding = 3, rgba32f) writeonly uniform image2D sg_img_b;
layout(set = 0, binding = 4, rgba32f) writeonly uniform image2D sg_img_c;
#define A(v) imageStore(sg_img_a, p, (v))
#define B(v) imageStore(sg_img_b, p, (v))
#define C(v) imageStore(sg_img_c, p, (v))
void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= sg_size.x || p.y >= sg_size.y) return;""" + PROBE + "}\n"


@pytest.mark.parametrize("source,stage", [(FRAG, ""), (COMP, ""), (COMP, "comp")],
                         ids=["frag", "compute-detected", "compute-declared"])
def test_every_path_follows_the_same_conventions(source, stage):
    req = convention_request(source, stage)
    assert_conventions(runner_for("vulkan").run(req), req)


def test_the_shipped_module_runs_not_the_source_beside_it():
    """A request carrying a module (what a pack ships) runs those bytes: here the module of
    another source, so the source's own output would show."""
    runner = runner_for("vulkan")
    other = FRAG.replace("texelFetch(inp, p, 0) * u_gain", "vec4(7.0)")
    req = convention_request(FRAG)
    req.binary = compile_source(targets()["vulkan"], other, "frag", "k")
    assert np.all(runner.run(req)["a"] == 7.0)
    req.binary = b"\x03\x02\x23\x07" * 2
    with pytest.raises(CompileError, match="not SPIR-V"):
        runner.run(req)


def _sum_body(n: int) -> str:
    return "sg_out_o = " + " + ".join(f"u_v{i}" for i in range(n)) + \
        " + vec4(vec2(sg_size), 0.0, 0.0);"


@pytest.mark.parametrize("n,kind", [(7, "push_constant"), (8, "uniform_buffer")])
def test_uniforms_go_in_push_constants_where_they_fit_else_a_uniform_buffer(n, kind):
    """7 vec4 + sg_size is 120 bytes (push constants, within 128); 8 vec4 + sg_size is 136
    (a uniform buffer at the binding after the inputs). Both run with every value at its
    offset."""
    t = targets()["vulkan"]
    src = render_source(t, _sum_body(n) + " sg_out_o += fetch(tex, sg_pixel);", "sg_u",
                        textures=["tex"], outputs=["o"],
                        uniforms=[(f"u_v{i}", "vec4") for i in range(n)])
    if kind == "push_constant":
        assert "layout(push_constant, std140) uniform SG_Params" in src
    else:
        assert "layout(set = 0, binding = 1, std140) uniform SG_Params" in src
    values = {f"u_v{i}": ("vec4", (i + 1.0, 10.0 * i, -0.5 * i, 2.0 ** -i)) for i in range(n)}
    tex = np.random.default_rng(1).uniform(0, 1, (3, 5, 4)).astype(np.float32)
    out = runner_for("vulkan").run(RunRequest(src, "sg_u", (5, 3), {"tex": tex},
                                              uniforms=values, outputs=["o"]))["o"]
    want = np.sum([np.float32(v) for _, v in values.values()], axis=0, dtype=np.float32)
    want = want + np.array([5, 3, 0, 0], np.float32) + tex
    np.testing.assert_allclose(out, want, rtol=1e-6)


def test_compute_and_fragment_forms_of_a_technique_agree_bit_for_bit():
    """The same technique body through entry.j2 and entry_comp.j2 (storage images at the
    bindings after the inputs) gives the same pixels."""
    tech = techniques()["skin_oily_blinn_phong"]
    t = targets()["vulkan"]
    v = default_variant(tech, t, uniforms=True)
    body, functions = technique_text(v)
    size = (24, 10)
    inputs = make_inputs(tech.inputs, size, 0)
    uniforms = {f"u_{p.name}": (p.type, p.value) for p in v.uniforms}
    out = {}
    for stage in ("frag", "comp"):
        src = render_source(t, body, v.entry, textures=list(tech.inputs),
                            uniforms=[(f"u_{p.name}", p.type) for p in v.uniforms],
                            outputs=list(tech.outputs), functions=functions, stage=stage)
        out[stage] = runner_for("vulkan").run(RunRequest(
            src, v.entry, size, inputs, uniforms=uniforms, outputs=list(tech.outputs),
            stage=stage))
    for o in tech.outputs:
        assert np.array_equal(out["frag"][o], out["comp"][o]), o


def test_the_linear_filter_probe_runs_on_vulkan():
    """Validation's filter probe (runners.base) measures this device's filter: a weight per
    probe fraction, within the 2^-4 of the coarsest filter Vulkan allows
    (subTexelPrecisionBits >= 4, Vulkan 1.1 "Required Limits")."""
    w = runner_for("vulkan").filter_weights()
    assert w.shape == (PROBE_N,)
    assert np.max(np.abs(w - probe_fractions())) <= 1 / 16


@pytest.mark.parametrize("source", [FRAG, COMP], ids=["frag", "compute"])
@pytest.mark.parametrize("clock", ["wall", "device"])
def test_the_pass_timer_times_the_pass_alone_on_either_clock(source, clock, monkeypatch):
    """lavapipe is a CPU device (wall time minus an empty pass); the GPU path (timestamps
    around the pass) runs here too by pretending it is not."""
    r = runner_for("vulkan")
    if clock == "device":
        monkeypatch.setattr(type(r), "on_cpu", property(lambda self: False))
    req = convention_request(source, "")
    t = r.time_pass(req, repeat=3, warmup=1)
    assert len(t.samples) == 3 and all(s > 0 for s in t.samples)
    assert (t.method, len(t.empty)) == (("wall-minus-empty", 3) if clock == "wall" else
                                        ("timestamps", 0))
