"""shadergen: material DSL -> GLSL / OpenCL C shader packs, validated by execution.

Public API (see README "Python API"): ``build``, ``inspect``, ``run_technique``,
``run_reference``, ``validate_file``; the exceptions a caller catches: ``ShadergenError``
(bad input: a DSL error, a bad pack, a bad argument), ``BackendUnavailable`` (a backend
cannot start here), ``CompileError`` (a backend rejected the generated source).
"""
__version__ = "0.1.0"

from .api import build, inspect, run_reference, run_technique, validate_file  # noqa: E402
from .errors import ShadergenError  # noqa: E402
from .runners import BackendUnavailable, CompileError  # noqa: E402

__all__ = ["__version__", "BackendUnavailable", "CompileError", "ShadergenError", "build",
           "inspect", "run_reference", "run_technique", "validate_file"]
