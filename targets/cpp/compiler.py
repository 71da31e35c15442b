"""The machine's C++ compiler, shared by the cpp target's runner and strict check: which one
($CXX, else target.toml `compilers` in order), whether it compiles C++17, and one call that
compiles a set of files in a scratch folder and returns its log with the paths taken out."""
from __future__ import annotations

import functools
import os
import shlex
import shutil
import subprocess
import tempfile
from pathlib import Path


class NoCompiler(Exception):
    """No working C++17 compiler here; str() says what was tried."""


@functools.cache
def find(candidates: tuple[str, ...]) -> tuple[list[str], str]:
    """(the compiler command, its version line): $CXX when set, else the first of
    `candidates` on PATH that compiles a C++17 program; raises NoCompiler."""
    tried = []
    env = os.environ.get("CXX", "").strip()
    for cand in ([env] if env else []) + list(candidates):
        cmd = shlex.split(cand)
        path = shutil.which(cmd[0]) if cmd else None
        if not path:
            tried.append(f"{cand} (not found)")
            continue
        ok, log = compile_files([path, *cmd[1:]], {"probe.cpp": _PROBE},
                                ["-std=c++17", "-fsyntax-only", "probe.cpp"])
        if not ok:
            tried.append(f"{cand} (does not compile C++17: {log.strip()[:200]})")
            continue
        r = subprocess.run([path, *cmd[1:], "--version"], capture_output=True, text=True,
                           timeout=60)
        version = (r.stdout.splitlines() or [cand])[0].strip()
        return [path, *cmd[1:]], version
    raise NoCompiler("no C++17 compiler found (tried " + ", ".join(tried) +
                     "; install one, e.g. apt install g++, or set CXX)")


# std::optional is C++17: an older default standard would not have it
_PROBE = "#include <cmath>\n#include <optional>\nint main() { std::optional<float> f = std::sqrt(2.0f); return f ? 0 : 1; }\n"


def compile_files(cmd: list[str], files: dict[str, str], args: list[str],
                  timeout: float = 300) -> tuple[bool, str]:
    """Write `files` (name -> text) into a scratch folder and run `cmd args` there; returns
    (ok, log), the folder's path replaced by nothing in the log (so it reads `driver.cpp:3:`)."""
    with tempfile.TemporaryDirectory(prefix="shadergen-cpp-") as d:
        for name, text in files.items():
            Path(d, name).write_text(text, encoding="utf-8")
        r = subprocess.run([*cmd, *args], cwd=d, capture_output=True, text=True,
                           timeout=timeout)
    log = (r.stdout + r.stderr).replace(d + os.sep, "").replace(d, ".")
    return r.returncode == 0, log
