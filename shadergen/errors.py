"""Diagnostics and exit codes: the error half of shadergen's interface.

Every user-facing failure is a ShadergenError carrying one or more Diagnostics; the CLI prints
them as ``file:line:col: severity: message`` with the source line and a caret, and exits with
the error's code. Tracebacks are reserved for bugs in shadergen itself.
"""
from __future__ import annotations

import functools
import json
import re
from dataclasses import dataclass, field
from enum import IntEnum


class ExitCode(IntEnum):
    """Documented in README.md ("Exit codes"); keep the two in step."""

    OK = 0
    CHECK_FAILED = 1      # validation or stress check found a real numerical failure
    BAD_INPUT = 2         # DSL error, bad usage, unreadable file
    MISSING_BACKEND = 3   # a required backend or tool is not available
    INTERNAL = 70         # a bug in shadergen (EX_SOFTWARE)


@dataclass(frozen=True)
class Span:
    """A region of a source file; line and col are 1-based, end is exclusive."""

    file: str
    line: int
    col: int
    end_line: int | None = None
    end_col: int | None = None


@dataclass
class Diagnostic:
    message: str
    span: Span | None = None
    severity: str = "error"          # "error" | "warning" | "note"
    hint: str | None = None
    code: str | None = None          # stable identifier, e.g. "E-unknown-technique"

    def to_json(self) -> dict:
        d: dict = {"severity": self.severity, "message": self.message}
        if self.code:
            d["code"] = self.code
        if self.span:
            d.update(file=self.span.file, line=self.span.line, col=self.span.col)
            if self.span.end_line is not None:
                d.update(end_line=self.span.end_line, end_col=self.span.end_col)
        if self.hint:
            d["hint"] = self.hint
        return d

    def render(self, sources: dict[str, str] | None = None) -> str:
        where = f"{self.span.file}:{self.span.line}:{self.span.col}: " if self.span else "shadergen: "
        out = [f"{where}{self.severity}: {self.message}"]
        text = (sources or {}).get(self.span.file) if self.span else None
        if text is not None:
            lines = _lines(text)
            if 0 < self.span.line <= len(lines):
                width = 1
                if self.span.end_line == self.span.line and self.span.end_col:
                    width = max(1, self.span.end_col - self.span.col)
                src, caret_col, width = _excerpt(lines[self.span.line - 1].expandtabs(1),
                                                 self.span.col, width)
                out.append(f"  {src}")
                out.append("  " + " " * (caret_col - 1) + "^" + "~" * (width - 1))
        if self.hint:
            out.append(f"  hint: {self.hint}")
        return "\n".join(out)


EXCERPT_WIDTH = 100   # a longer source line is shown as a window around the caret


_LINE_END = re.compile(r"\r\n|\r|\n")


@functools.lru_cache(maxsize=8)
def _lines(text: str) -> list[str]:
    """Lines as the parser counts them: CR LF, CR or LF end one (str.splitlines would also
    split at form feeds and U+2028, and the caret would show another line)."""
    return _LINE_END.split(text)


def _excerpt(line: str, col: int, width: int) -> tuple[str, int, int]:
    """(shown text, caret column in it, caret width): long lines (generated or hostile files)
    become a window of EXCERPT_WIDTH characters around the span, marked with '...'."""
    if len(line) <= EXCERPT_WIDTH:
        return line, col, width
    start = max(0, min(col - 1 - EXCERPT_WIDTH // 3, len(line) - EXCERPT_WIDTH))
    shown = line[start:start + EXCERPT_WIDTH]
    prefix = "..." if start else ""
    suffix = "..." if start + EXCERPT_WIDTH < len(line) else ""
    caret = col - start + len(prefix)
    return prefix + shown + suffix, caret, max(1, min(width, EXCERPT_WIDTH - (col - 1 - start)))


@dataclass
class ShadergenError(Exception):
    """A failure the user can fix; never shown with a traceback."""

    diagnostics: list[Diagnostic]
    exit_code: ExitCode = ExitCode.BAD_INPUT
    sources: dict[str, str] = field(default_factory=dict)

    def __str__(self) -> str:
        return "\n".join(d.render(self.sources) for d in self.diagnostics)

    def to_json(self) -> str:
        return json.dumps({"exit_code": int(self.exit_code),
                           "diagnostics": [d.to_json() for d in self.diagnostics]}, indent=2)


def fail(message: str, span: Span | None = None, hint: str | None = None,
         exit_code: ExitCode = ExitCode.BAD_INPUT, code: str | None = None) -> ShadergenError:
    """Build (not raise) a one-diagnostic error: ``raise fail(...)``."""
    return ShadergenError([Diagnostic(message, span, hint=hint, code=code)], exit_code)
