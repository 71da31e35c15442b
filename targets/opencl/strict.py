"""The strict check of OpenCL C sources: two front ends, so what one vendor's compiler accepts
beyond the standard is caught here: a build on the OpenCL platform (PoCL) with the target's
build_options plus strict_build_options (-Werror), and clang in pedantic OpenCL C 1.2 mode
(target.toml `clang`; NVIDIA's compiler rejected the variadic macros PoCL took). Plus what no
compiler flags: clang accepts `x * 2.0` silently (double arithmetic in a float kernel), so the
source may contain no `double` and no unsuffixed float literal. The check never relies on
-cl-single-precision-constant (which would hide such literals instead of removing them)."""
from __future__ import annotations

import functools
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

from shadergen.strict import ToolMissing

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
def clang() -> str:
    tool = shutil.which("clang")
    if not tool:
        raise ToolMissing("clang is not installed (apt install clang): it is the second "
                          "OpenCL C front end of the strict check")
    return tool


def check_clang(t, source: str) -> tuple[bool, str]:
    """clang's OpenCL C front end with the target's `clang` arguments (every warning an
    error, pedantic)."""
    with tempfile.TemporaryDirectory() as d:
        f = Path(d) / "kernel.cl"
        f.write_text(source, encoding="utf-8")
        r = subprocess.run([clang(), "-x", "cl", *t.options["clang"], str(f)],
                           capture_output=True, text=True, timeout=60)
    log = (r.stdout + r.stderr).replace(str(f), "<source>")
    return r.returncode == 0 and not log.strip(), log


def check(t, source: str, stage: str | None = None) -> tuple[bool, str]:
    """(ok, log): the platform build with -Werror, clang pedantic, and the double scan (a
    kernel has one stage: `stage` is not used)."""
    from shadergen.runners import BackendUnavailable, get_runner
    from shadergen.runners.base import CompileError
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
    try:
        ok, log = check_clang(t, source)
    except ToolMissing:
        if problems:          # what the platform build and the scan found still counts
            return False, "\n".join(problems + ["(clang, the second front end, is missing)"])
        raise
    if not ok:
        problems.append("clang -x cl: " + log.strip())
    return not problems, "\n".join(problems)
