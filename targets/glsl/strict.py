"""The strict check of GLSL sources (and of every target deriving from glsl: GLSL ES 3.10
reuses it, the `#version` line telling glslang which language it reads): glslangValidator,
the Khronos reference front end, for the file's stage, with target.toml [glslang]'s
arguments per stage. Warnings fail too."""
from __future__ import annotations

import functools
import shutil
import subprocess
import tempfile
from pathlib import Path

from shadergen.strict import ToolMissing


@functools.cache
def glslang() -> str:
    tool = shutil.which("glslangValidator")
    if not tool:
        raise ToolMissing("glslangValidator is not installed (apt install glslang-tools)")
    return tool


def check(t, source: str, stage: str | None = None) -> tuple[bool, str]:
    """(ok, log) of glslangValidator on `source` as a `stage` shader (default: t's)."""
    stage = stage or t.stage
    args = t.options["glslang"][stage]
    with tempfile.TemporaryDirectory() as d:
        f = Path(d) / f"shader.{stage}"
        f.write_text(source, encoding="utf-8")
        r = subprocess.run([glslang(), *args, str(f)], capture_output=True, text=True,
                           timeout=60)
    log = (r.stdout + r.stderr).replace(str(f), "<source>")
    # glslangValidator prints warnings but exits 0 on them: strict means no warning either.
    ok = r.returncode == 0 and "WARNING" not in log
    return ok, log
