"""The glsl_es runner: `#version 310 es` fragment passes on the desktop GL 4.5 context (an ES
vertex shader links with them), following the runner conventions; compute as glsl's."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen.runners.base import CompileError
from shadergen.targets.glsl_es.runner import GLSLESRunner
from shadergen.targets.glsl.runner import GLSLRunner
from shadergen.testing import assert_conventions, convention_request, runner_for

FRAG_ES = """#version 310 es
precision highp float;
precision highp int;
layout(binding = 0) uniform highp sampler2D inp;
layout(binding = 1) uniform highp sampler2D lin;
uniform float u_gain;
uniform ivec2 sg_size;
layout(location = 0) out highp vec4 sg_frag_a;
layout(location = 1) out highp vec4 sg_frag_b;
layout(location = 2) out highp vec4 sg_frag_c;
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec2 uv = (vec2(p) + vec2(1.0, 0.5)) / vec2(sg_size);
    sg_frag_a = texelFetch(inp, p, 0) * u_gain;
    sg_frag_b = texture(lin, uv);
    sg_frag_c = vec4(texelFetch(inp, clamp(p + ivec2(3, 0), ivec2(0), sg_size - 1), 0).x,
                     float(p.x), float(p.y), 1.0);
}
"""


def test_es_fragment_passes_follow_the_same_conventions():
    runner = runner_for("glsl_es")
    assert isinstance(runner, GLSLESRunner) and isinstance(runner, GLSLRunner)
    req = convention_request(FRAG_ES)
    assert_conventions(runner.run(req), req)


def test_an_es_source_needs_the_es_runner():
    # desktop and ES stages do not link: the glsl runner's desktop vertex shader rejects it
    es = runner_for("glsl_es").run(convention_request(FRAG_ES))
    with pytest.raises(CompileError):
        runner_for("glsl").run(convention_request(FRAG_ES))
    assert np.isfinite(es["a"]).all()
