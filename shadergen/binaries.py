"""Compiled forms a target ships beside its sources (target.toml `[binary]`).

A target whose engines load compiled programs (Vulkan: SPIR-V) declares the tool that makes
them, and every source of that target is compiled by it into the pack beside the source
(`<material>/<slot>.<ext>`), then checked by the declared `checks` (spirv-val). The engine
knows no tool by name: the command lines are data,

    [binary]
    ext = "spv"                                  # the file beside the source
    tool = "glslangValidator"                    # found on PATH
    install = "apt install glslang-tools"        # said when it is missing
    version = ["--version"]                      # its output is part of the cache key
    args = ["-V", "-S", "{stage}", "-e", "{entry}", "-o", "{output}", "{input}"]
    checks = [{ tool = "spirv-val", args = ["{output}"], install = "..." }]

with `{stage}` (frag, comp, vert), `{entry}` (the program's entry point), `{input}` and
`{output}` (scratch files) filled in. A compiler costs tens of milliseconds a program, so
outputs are cached by the hash of everything they are made from (tool path and version,
arguments, checks, stage, entry, source), in $SHADERGEN_BINARY_CACHE or
<tmp>/shadergen-bin-<uid>: a rebuild of an unchanged scene runs no compiler. Only binaries
that passed every check are cached.
"""
from __future__ import annotations

import functools
import hashlib
import json
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

from .backend_errors import BackendUnavailable, CompileError


class ToolMissing(BackendUnavailable):
    """A tool of a target's [binary] is not installed here; str() says which and how."""


def declared(t) -> dict | None:
    """Target t's [binary] declaration, or None (it ships sources only)."""
    return t.options.get("binary")


def file_for(v) -> str | None:
    """The pack path of variant v's compiled form (beside its source), or None."""
    d = declared(v.target)
    return f"{v.material}/{v.slot}.{d['ext']}" if d else None


def support_file(t, path: str) -> str | None:
    """The pack path of the compiled form of a support file of target t (its full-screen
    vertex program: `sg_fullscreen.vk.vert` -> `sg_fullscreen.spv`), or None."""
    d = declared(t)
    return f"{path.split('.', 1)[0]}.{d['ext']}" if d else None


@functools.cache
def _tool(name: str, install: str) -> str:
    path = shutil.which(name)
    if not path:
        raise ToolMissing(f"{name} is not installed ({install})" if install else
                          f"{name} is not installed")
    return path


@functools.cache
def _version(path: str, args: tuple[str, ...]) -> str:
    if not args:
        return ""
    r = subprocess.run([path, *args], capture_output=True, text=True, timeout=60)
    return r.stdout + r.stderr


def cache_dir() -> Path:
    d = os.environ.get("SHADERGEN_BINARY_CACHE") or os.path.join(
        tempfile.gettempdir(), f"shadergen-bin-{os.getuid() if hasattr(os, 'getuid') else 0}")
    Path(d).mkdir(parents=True, exist_ok=True)
    return Path(d)


def _fill(args, values: dict) -> list[str]:
    return [a.format(**values) for a in args]


def _run(cmd: list[str], scratch: str) -> tuple[int, str]:
    r = subprocess.run(cmd, cwd=scratch, capture_output=True, text=True, timeout=120)
    # scratch paths would make every log differ: the file is "<source>" / "<binary>"
    log = (r.stdout + r.stderr).replace(os.path.join(scratch, "in"), "<source>")
    return r.returncode, log.replace(os.path.join(scratch, "out"), "<binary>")


def compile_source(t, source: str, stage: str, entry: str = "main") -> bytes:
    """Target t's compiled form of `source` as a `stage` program whose entry point is
    `entry`: from the cache, else made by the declared tool and checked. Raises ToolMissing
    (the backend cannot be built here) or CompileError (the tool or a check rejected it; the
    log names the tool)."""
    d = declared(t)
    if d is None:
        raise ValueError(f"target {t.name} declares no [binary]")
    compiler = _tool(d["tool"], d.get("install", ""))
    checks = [(_tool(c["tool"], c.get("install", "")), c["args"]) for c in d.get("checks", [])]
    key = hashlib.sha256(json.dumps(
        [compiler, _version(compiler, tuple(d.get("version", ()))), d["args"],
         [(p, _version(p, tuple(c.get("version", ()))), a)
          for (p, a), c in zip(checks, d.get("checks", []))],
         stage, entry, source]).encode()).hexdigest()
    cached = cache_dir() / f"{key}.{d['ext']}"
    if cached.is_file():
        return cached.read_bytes()
    with tempfile.TemporaryDirectory(prefix="shadergen-bin-") as scratch:
        src, out = os.path.join(scratch, "in"), os.path.join(scratch, "out")
        Path(src).write_text(source, encoding="utf-8")
        values = {"stage": stage, "entry": entry, "input": src, "output": out}
        rc, log = _run([compiler, *_fill(d["args"], values)], scratch)
        if rc != 0 or not os.path.isfile(out):
            raise CompileError(f"{d['tool']} rejected the {t.name} source:\n{log}")
        for (path, args), c in zip(checks, d.get("checks", [])):
            rc, check_log = _run([path, *_fill(args, values)], scratch)
            if rc != 0:
                raise CompileError(f"{c['tool']} rejected the {d['tool']} output of the "
                                   f"{t.name} source:\n{check_log}")
        data = Path(out).read_bytes()
    tmp = cached.with_suffix(f".{os.getpid()}.tmp")   # concurrent builds: whole files only
    tmp.write_bytes(data)
    os.replace(tmp, cached)
    return data
