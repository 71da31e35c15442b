"""shadergen: material DSL -> GLSL / OpenCL C shader packs, validated by execution.

Public API (see README "Python API"): ``build``, ``inspect``, ``run_technique``,
``run_reference``, ``validate_file``; the exceptions a caller catches: ``ShadergenError``
(bad input: a DSL error, a bad pack, a bad argument), ``BackendUnavailable`` (a backend
cannot start here), ``CompileError`` (a backend rejected the generated source).
"""
__version__ = "0.1.0"

# The API is imported when first used (PEP 562), so `import shadergen` and the CLI's
# startup stay cheap (docs/performance.md).
_FROM = {"build": "api", "inspect": "api", "run_reference": "api", "run_technique": "api",
         "validate_file": "api", "ShadergenError": "errors", "BackendUnavailable": "runners",
         "CompileError": "runners"}


def __getattr__(name: str):
    if name in _FROM:
        import importlib
        return getattr(importlib.import_module(f".{_FROM[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

__all__ = ["__version__", "BackendUnavailable", "CompileError", "ShadergenError", "build",
           "inspect", "run_reference", "run_technique", "validate_file"]
