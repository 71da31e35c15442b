"""Strict checks of generated sources, stricter than the runtimes that execute them.

- GLSL and GLSL ES: glslangValidator (the Khronos reference front end) for the file's stage
  and `#version`; its arguments per stage come from target.toml [glslang].
- OpenCL C: two front ends, so what one vendor's compiler accepts beyond the standard is
  caught here: a build on the OpenCL platform (PoCL) with the target's build options plus
  strict_build_options (-Werror), and clang in pedantic OpenCL C 1.2 mode (target.toml
  `clang`; NVIDIA's compiler rejected the variadic macros PoCL took). Plus what no compiler
  flags: clang accepts `x * 2.0` silently (double arithmetic in a float kernel), so the
  source may contain no `double` and no unsuffixed float literal. The check never relies on
  -cl-single-precision-constant (which would hide such literals instead of removing them).

`catalog_variants()` renders every declared technique for every target (all parameters
folded, and once more with every uniform-capable parameter a uniform), so a technique is
checked the moment its folder exists.
"""
from __future__ import annotations

import functools
import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

from . import ir
from .catalog import Technique
from .plan import Variant
from .render import render_source, render_variant
from .target import Target, targets


class ToolMissing(Exception):
    """The checker this target needs is not installed here; str() says which."""


@dataclass
class StrictResult:
    target: str
    what: str          # file name or technique/variant label
    ok: bool
    log: str = ""

    def __str__(self) -> str:
        return f"{self.what} [{self.target}]: {'ok' if self.ok else 'FAILED'}" + \
            ("" if self.ok else "\n" + self.log.strip())


# Comments and string-free C: a decimal float literal with no f suffix is a double.
_COMMENT = re.compile(r"//[^\n]*|/\*.*?\*/", re.S)
_UNSUFFIXED = re.compile(r"(?<![\w.])(?:\d+\.\d*|\.\d+|\d+(?=[eE]))(?:[eE][+-]?\d+)?(?![\w.])")
_DOUBLE = re.compile(r"\bdouble\d*\b|\bcl_khr_fp64\b")


def double_hazards(source: str) -> list[str]:
    """Every place where double arithmetic could enter an OpenCL kernel: `double` types or
    the fp64 extension, and float literals without an f suffix (C makes those double)."""
    found = []
    for n, line in enumerate(_COMMENT.sub(lambda m: re.sub(r"[^\n]", " ", m.group()), source)
                             .splitlines(), 1):
        for m in _DOUBLE.finditer(line):
            found.append(f"line {n}: `{m.group()}`")
        for m in _UNSUFFIXED.finditer(line):
            found.append(f"line {n}: unsuffixed literal `{m.group()}` (double in OpenCL C)")
    return found


@functools.cache
def glslang() -> str:
    tool = shutil.which("glslangValidator")
    if not tool:
        raise ToolMissing("glslangValidator is not installed (apt install glslang-tools)")
    return tool


def check_glslang(t: Target, source: str, stage: str | None = None) -> tuple[bool, str]:
    args = t.options["glslang"][stage or t.stage]
    with tempfile.TemporaryDirectory() as d:
        f = Path(d) / f"shader.{stage or t.stage}"
        f.write_text(source, encoding="utf-8")
        r = subprocess.run([glslang(), *args, str(f)], capture_output=True, text=True,
                           timeout=60)
    log = (r.stdout + r.stderr).replace(str(f), "<source>")
    # glslangValidator prints warnings but exits 0 on them: strict means no warning either.
    ok = r.returncode == 0 and "WARNING" not in log
    return ok, log


@functools.cache
def clang() -> str:
    tool = shutil.which("clang")
    if not tool:
        raise ToolMissing("clang is not installed (apt install clang): it is the second "
                          "OpenCL C front end of the strict check")
    return tool


def check_clang(t: Target, source: str) -> tuple[bool, str]:
    """clang's OpenCL C front end with the target's `clang` arguments (every warning an
    error, pedantic)."""
    with tempfile.TemporaryDirectory() as d:
        f = Path(d) / "kernel.cl"
        f.write_text(source, encoding="utf-8")
        r = subprocess.run([clang(), "-x", "cl", *t.options["clang"], str(f)],
                           capture_output=True, text=True, timeout=60)
    log = (r.stdout + r.stderr).replace(str(f), "<source>")
    return r.returncode == 0 and not log.strip(), log


def check_opencl(t: Target, source: str) -> tuple[bool, str]:
    from .runners import BackendUnavailable, get_runner
    from .runners.base import CompileError
    options = list(t.options.get("build_options", [])) + \
        list(t.options.get("strict_build_options", []))
    problems = []
    if "-Werror" not in options or not any(o.startswith("-cl-std=") for o in options):
        problems.append(f"build options {options} lack -Werror / -cl-std=")
    if "-cl-single-precision-constant" in options:
        problems.append("-cl-single-precision-constant would hide double literals")
    problems += double_hazards(source)
    try:
        runner = get_runner(t.runner)
    except BackendUnavailable as e:
        raise ToolMissing(f"no OpenCL platform to build on: {e}")
    try:
        runner.build(source, options)
    except CompileError as e:
        problems.append(str(e))
    ok, log = check_clang(t, source)
    if not ok:
        problems.append("clang -x cl: " + log.strip())
    return not problems, "\n".join(problems)


def check_source(t: Target, source: str, what: str = "", stage: str | None = None
                 ) -> StrictResult:
    """Strict-check one finished source of target t; raises ToolMissing."""
    kind = t.options.get("strict")
    if kind == "glslang":
        ok, log = check_glslang(t, source, stage)
    elif kind == "opencl":
        ok, log = check_opencl(t, source)
    else:
        raise ToolMissing(f"target {t.name} declares no strict checker (target.toml `strict`)")
    return StrictResult(t.name, what, ok, log)


def default_variant(tech: Technique, t: Target, uniforms: bool) -> Variant:
    """A variant with every parameter at its default; uniform where allowed if `uniforms`."""
    params = {n: ir.ParamValue(n, p.type, p.default, uniforms and p.uniform)
              for n, p in tech.params.items()}
    return Variant("strict", tech.slot, tech, t, params)


def catalog_variants(tech: Technique) -> list[Variant]:
    """What the strict check renders for one technique: every target, folded and uniform."""
    out = []
    for t in targets().values():
        out.append(default_variant(tech, t, False))
        if any(p.uniform for p in tech.params.values()):
            out.append(default_variant(tech, t, True))
    return out


def check_variant(v: Variant) -> StrictResult:
    label = f"{v.technique.name} ({'uniforms' if v.uniforms else 'folded'})"
    return check_source(v.target, render_variant(v), label,
                        v.target.stage_for(v.technique.stage))


def check_pack_folder(folder: Path) -> list[StrictResult]:
    """Strict-check every source file of a pack on disk (as shipped), each for its stage."""
    from .pack import load_pack
    return [check_source(e.variant.target, e.source, e.variant.file,
                         e.variant.target.stage_for(e.variant.technique.stage))
            for e in load_pack(folder).entries]


def check_stage(t: Target, body: str, stage: str, textures=(), outputs=("out",),
                uniforms=()) -> StrictResult:
    """Strict-check a bare dialect body in one of t's stages (entry points, prelude);
    `uniforms` as in render_source: (name, parameter type) pairs."""
    src = render_source(t, body, "sg_strict", textures=textures, outputs=outputs, stage=stage,
                        uniforms=uniforms)
    return check_source(t, src, f"<{stage} entry>", stage)


__all__ = ["StrictResult", "ToolMissing", "catalog_variants", "check_pack_folder",
           "check_source", "check_stage", "check_variant", "double_hazards"]
