"""What a backend raises when it cannot run here or rejects a source (re-exported by
shadergen.runners.base): a module of its own so that a build, which compiles shipped forms
(shadergen.binaries) but runs nothing, does not import numpy and the runners."""
from __future__ import annotations


class BackendUnavailable(Exception):
    """The backend cannot start here (library, driver or device missing); str() says why."""


class CompileError(Exception):
    """The backend rejected the generated source; str() carries the compiler log."""

    def head(self, n: int = 5) -> list[str]:
        """The log's first n error lines (the first n lines where none says error): what a
        one-screen summary shows; the whole log goes in the report."""
        lines = [ln.rstrip() for ln in str(self).splitlines() if ln.strip()]
        errors = [ln for ln in lines if "error" in ln.lower() and "errors generated" not in ln]
        return (errors or lines)[:n]
