"""The strict check of Vulkan sources: glslangValidator for Vulkan 1.1 as for GLSL (target.toml
[glslang]; warnings fail), then the shipped compile itself (shadergen.binaries: glslang to
SPIR-V and spirv-val for the Vulkan 1.1 environment), so what is checked is what ships."""
from __future__ import annotations

from shadergen.binaries import compile_source
from shadergen.runners.base import BackendUnavailable, CompileError
from shadergen.strict import ToolMissing
from shadergen.targets.glsl.strict import check as glslang_check


def check(t, source: str, stage: str | None = None) -> tuple[bool, str]:
    ok, log = glslang_check(t, source, stage)
    if not ok:
        return ok, log
    try:
        compile_source(t, source, stage or t.stage)
    except BackendUnavailable as e:
        raise ToolMissing(str(e))
    except CompileError as e:
        return False, str(e)
    return True, log
