"""Backends that execute generated sources: one Runner per target runtime, one interface.

Execution is kept apart from code generation (loopy's split): a runner gets finished source
text plus the variant's interface (textures, uniforms, outputs) and returns float32 arrays.
This package holds the generic part (base.py); each runner lives in its target's folder,
targets/<t>/runner.py, named by that target's target.toml `runner` key:

- ``runner = "glsl"``: the Runner subclass defined in targets/glsl/runner.py
  (``shadergen.targets.glsl.runner``);
- ``runner = "glsl:GLSLRunner"`` or ``"some.module:Class"``: that class.
"""
from __future__ import annotations

import functools
import importlib

from .base import (BackendUnavailable, CompileError, PassTimes, Runner, RunRequest,
                   parse_device)

_cache: dict[tuple[str, str | None], Runner | BackendUnavailable] = {}


def _module_name(folder_or_module: str) -> str:
    return folder_or_module if "." in folder_or_module else \
        f"shadergen.targets.{folder_or_module}.runner"


def runner_path(name: str) -> str | None:
    """``module:Class`` of runner `name` (a target.toml `runner` value), or None when no
    target folder provides it. Imports the module."""
    from ..resources import targets_root
    if ":" in name:
        mod, cls = name.split(":", 1)
        return f"{_module_name(mod)}:{cls}"
    if "." not in name and not (targets_root() / name / "runner.py").is_file():
        return None
    mod = importlib.import_module(_module_name(name))
    defined = [c for c in vars(mod).values() if isinstance(c, type) and issubclass(c, Runner)
               and c.__module__ == mod.__name__]
    if len(defined) != 1:
        raise ImportError(f"{mod.__name__} defines {len(defined)} Runner classes; name one in "
                          f"target.toml (runner = \"{name}:Class\")")
    return f"{mod.__name__}:{defined[0].__name__}"


@functools.cache
def runner_paths() -> dict[str, str]:
    """Runner name -> ``module:Class``, for every runner a target declares (discovered from
    targets/*/target.toml on first use: the registry needs the target folders read)."""
    from ..target import targets
    names = sorted({t.runner for t in targets().values()})
    return {n: p for n in names if (p := runner_path(n))}


def get_runner(name: str, device: str | None = None) -> Runner:
    """The runner `name` (a target's target.toml `runner`) on `device` (see runners.base;
    None = environment and defaults), created once per (name, device); raises
    BackendUnavailable."""
    key = (name, device or None)
    if key not in _cache:
        path = runner_paths().get(name) or runner_path(name)
        if path is None:
            raise BackendUnavailable(f"no runtime to execute '{name}' sources on this machine")
        mod, cls = path.split(":")
        try:
            _cache[key] = getattr(importlib.import_module(mod), cls)(device)
        except BackendUnavailable as e:
            _cache[key] = e           # remembered: the reason is the same on every call
    got = _cache[key]
    if isinstance(got, BackendUnavailable):
        raise got
    return got


def can_start(name: str, device: str | None = None) -> bool:
    """Whether runner `name` starts here (on `device`)."""
    try:
        get_runner(name, device)
    except BackendUnavailable:
        return False
    return True


def runnable_targets(names=None) -> list[str]:
    """The targets (of `names`; default: every target) whose runner can start here, sorted."""
    from ..target import targets
    return [n for n, t in sorted(targets().items())
            if (names is None or n in names) and can_start(t.runner)]


__all__ = ["BackendUnavailable", "CompileError", "PassTimes", "Runner", "RunRequest", "can_start",
           "get_runner", "parse_device", "runnable_targets", "runner_path", "runner_paths"]
