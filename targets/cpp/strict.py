"""The strict check of generated C++17 headers: the machine's C++ compiler (compiler.py) on a
file that includes the header, with target.toml `strict_options` (pedantic C++17, -Wall
-Wextra -Werror; -fsyntax-only), stricter than the validation build (runner.py), which takes
only `build_options`. A header that any warning flags fails, so game code built with warnings
as errors can include it."""
from __future__ import annotations

from shadergen.strict import ToolMissing
from shadergen.targets.cpp.compiler import NoCompiler, compile_files, find


def check(t, source: str, stage: str | None = None) -> tuple[bool, str]:
    """(ok, log) of compiling a file that includes `source` (as variant.hpp) in strict mode."""
    try:
        cmd, _ = find(tuple(t.options["compilers"]))
    except NoCompiler as e:
        raise ToolMissing(str(e))
    files = {"variant.hpp": source, "check.cpp": '#include "variant.hpp"\n'}
    ok, log = compile_files(cmd, files, [*t.options["strict_options"], "check.cpp"])
    return ok and not log.strip(), log
