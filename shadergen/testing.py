"""Helpers for tests of techniques and targets, shadergen's own and a studio's: a backend that
cannot start makes the test *skip* with the reason, never pass silently.

    from shadergen.testing import require_runner
"""
from __future__ import annotations

from pathlib import Path

import pytest

from .runners import BackendUnavailable, get_runner

# The checkout's examples (tests run from a checkout; the wheel ships no examples).
ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def require_runner(name: str):
    """The runner `name`, or pytest.skip('skipped: <why>') when it cannot start here."""
    try:
        return get_runner(name)
    except BackendUnavailable as e:
        pytest.skip(f"{name} backend unavailable: {e}")


@pytest.fixture
def glsl_runner():
    return require_runner("glsl")


@pytest.fixture
def opencl_runner():
    return require_runner("opencl")


@pytest.fixture
def both_runners():
    return require_runner("glsl"), require_runner("opencl")
