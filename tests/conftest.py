"""Shared test helpers (shadergen.testing), as fixtures for every test folder: tests/, each
technique's and each target's folder. Tests import them from shadergen.testing (pytest runs
with --import-mode=importlib, so test files of one name may live in several folders)."""
from shadergen.testing import (EXAMPLES, ROOT, both_runners, glsl_runner,  # noqa: F401
                               opencl_runner, require_runner)
