"""GLSL ES 3.10 fragment passes on the desktop OpenGL 4.5 context of the glsl target's runner.

GL 4.5 core includes GL_ARB_ES3_1_compatibility, so a desktop context (Mesa llvmpipe here)
compiles and runs `#version 310 es` shaders; the program needs an ES vertex shader too (ES
and desktop stages do not link). Conventions are those of GLSLRunner. Caveat: a desktop
driver evaluates mediump/lowp as highp, so this checks ES *semantics*, not fp16 precision
(docs/precision.md says why the glsl_es target keeps highp).
"""
from __future__ import annotations

from shadergen.runners.base import BackendUnavailable, CompileError, RunRequest
from shadergen.targets.glsl.runner import GLSLRunner, vertex_source

# The bandwidth probe (Runner.copy_request) in ES: ES and desktop stages do not link.
_COPY = """#version 310 es
precision highp float;
precision highp sampler2D;
layout(binding = 0) uniform sampler2D t;
layout(location = 0) out vec4 o;
void main() { o = texelFetch(t, ivec2(gl_FragCoord.xy), 0); }
"""

# the fragment stage an ES vertex program links with when only its varyings are captured
_EMPTY_FRAG = "#version 310 es\nvoid main() {}\n"


class GLSLESRunner(GLSLRunner):
    name = "glsl_es"

    def __init__(self, device: str | None = None):
        super().__init__(device)
        if "GL_ARB_ES3_1_compatibility" not in self.ctx.extensions:
            raise BackendUnavailable(f"{self.describe()} lacks GL_ARB_ES3_1_compatibility: "
                                     f"it cannot run GLSL ES 3.10")

    def copy_request(self, size: tuple[int, int]) -> RunRequest:
        req = super().copy_request(size)
        req.source = _COPY
        return req

    def describe(self) -> str:
        return super().describe() + " (GLSL ES 3.10 via ARB_ES3_1_compatibility)"

    def _vertex_program(self, source: str, varyings: tuple[str, ...]):
        """ES programs link only with both stages (GLSL ES 3.10 s4.3.4: in and out
        interfaces match at link): an empty ES fragment stage beside the vertex program."""
        key = (source, varyings)
        prog = self._programs.get(key)
        if prog is None:
            try:
                prog = self.ctx.program(vertex_shader=source, fragment_shader=_EMPTY_FRAG,
                                        varyings=list(varyings))
            except Exception as e:
                raise CompileError(str(e))
            self._programs[key] = prog
        return prog

    def _program(self, source: str, compute: bool):
        if compute:
            return super()._program(source, compute)
        prog = self._programs.get(source)
        if prog is None:
            try:
                prog = self.ctx.program(vertex_shader=vertex_source(self.name), fragment_shader=source)
            except Exception as e:
                raise CompileError(str(e))
            self._programs[source] = prog
        return prog
