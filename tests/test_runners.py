"""Runners: one interface, discovered from the target folders (target.toml `runner`), devices
chosen by spec or environment variable. Each target's runner is tested in its folder
(targets/<t>/test_runner.py), against the conventions of shadergen.testing (texel centres,
origin row 0 = pixel y 0, clamp to edge, linear filtering)."""
from __future__ import annotations

import importlib

import pytest

from shadergen.runners import (BackendUnavailable, Runner, can_start, get_runner,
                               parse_device, runnable_targets, runner_path, runner_paths)
from shadergen.target import targets
from shadergen.testing import every_target, runner_for


@pytest.mark.parametrize("target", every_target())
def test_every_target_s_runner_is_discovered_from_its_folder(target):
    t = targets()[target]
    assert t.runner in runner_paths()
    mod, cls = runner_paths()[t.runner].split(":")
    assert mod.startswith("shadergen.targets.") and mod.endswith(".runner")
    assert issubclass(getattr(importlib.import_module(mod), cls), Runner)
    # the class path form names the same class
    assert runner_path(f"{mod.split('.')[2]}:{cls}") == runner_paths()[t.runner]
    assert runner_path(f"{mod}:{cls}") == runner_paths()[t.runner]


@pytest.mark.parametrize("target", every_target())
def test_a_runner_is_created_once_per_device_and_describes_it(target):
    runner = runner_for(target)
    assert get_runner(targets()[target].runner) is runner
    assert runner.describe()
    assert target in runnable_targets() and can_start(targets()[target].runner)


def test_device_specs_parse():
    assert parse_device(None) == (None, None)
    assert parse_device("egl:1") == ("egl", 1)
    assert parse_device(":2") == (None, 2)
    assert parse_device("3") == (None, 3)
    assert parse_device("pocl") == ("pocl", None)
    with pytest.raises(BackendUnavailable):
        parse_device("pocl:x")


def test_unknown_runtime_is_unavailable_not_a_crash():
    with pytest.raises(BackendUnavailable, match="no runtime"):
        get_runner("metal")
    assert "metal" not in runner_paths() and runner_path("metal") is None
    assert not can_start("metal")
    assert runnable_targets(["metal"]) == []
