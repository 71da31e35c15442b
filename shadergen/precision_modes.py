"""The scene's `precision = high | medium | fast` (one vocabulary, docs/precision.md,
"Precision modes"): what each mode changes in a pack's sources, build options and storage,
and how validation and the stress judge it. One place for all of it: the plan stamps the
mode on every variant, render bakes its defines into the source, the manifest records it
(its own key, "precision"), validation and the stress run and judge it from here.

- high: float32 storage as declared, float32 arithmetic (highp), the guards on.
- medium: every float32 input and output of a program stored as float16 (binary16);
  SG_MEDIUM in the source: GLSL ES declares `mediump` its default float precision, float16
  arithmetic where the device has it (llvmpipe of Mesa 22.3 runs it as float16 in ES
  shaders: 1 + 1e-4 is 1, 9e4 is inf). Desktop GLSL and Vulkan's GLSL 4.50 sources keep
  float32 arithmetic (their precision qualifiers change nothing; Vulkan's shader-f16 would
  need float16 types in the templates), and this PoCL has no cl_khr_fp16: storage only.
- fast: SG_FAST in the source (the guards off: safe_normalize is normalize; OpenCL's
  sin/cos/tan/exp/exp2/log/log2/sqrt/rsqrt/powr are its native_* forms) and the target's
  fast_build_options (OpenCL: -cl-fast-relaxed-math).
"""
from __future__ import annotations

import numpy as np

MODES = ("high", "medium", "fast")
HALF_EPS = 2.0 ** -11           # binary16's unit roundoff (IEEE 754 binary16, p = 11)
DEFINES = {"high": (), "medium": ("SG_MEDIUM",), "fast": ("SG_FAST",)}
STORAGE = {"high": "as declared", "medium": "float16 for every float32 input, output and "
           "frame intermediate", "fast": "as declared"}


def defines(mode: str) -> list[str]:
    return list(DEFINES[mode])


def build_options(target, mode: str) -> list[str]:
    """The options a host passes when it builds the target's source (OpenCL's
    clBuildProgram): the target's, plus its fast_build_options in fast mode."""
    opts = list(target.options.get("build_options", []))
    return opts + (list(target.options.get("fast_build_options", [])) if mode == "fast" else [])


def stored_format(declared: str, mode: str) -> str:
    """How a resource declared `declared` is stored in this mode."""
    return "float16" if mode == "medium" and declared == "float32" else declared


def store(a: np.ndarray, declared: str, mode: str) -> np.ndarray:
    """`a` as stored in this mode (float16 rounding of float32 resources in medium)."""
    from .inputs import quantize
    return quantize(a, "float16") if stored_format(declared, mode) != declared else a


def tolerance(declared: float, mode: str) -> float:
    """A mode's tolerance from the technique's: medium adds binary16's unit roundoff of the
    stored output, judged relative above 1 (judged_relative) as float16's error is; high
    and fast (which no specification bounds: OpenCL C 1.2 s7.4 leaves native_* and relaxed
    math implementation-defined) keep the technique's."""
    return declared + (HALF_EPS if mode == "medium" else 0.0)


def cross_tolerance(declared: float, mode: str) -> float:
    """Two backends apart: each stored output within its own 2^-11 in medium."""
    return declared + (2 * HALF_EPS if mode == "medium" else 0.0)


def judged_relative(declared_relative: bool, mode: str) -> bool:
    return declared_relative or mode == "medium"


def gated(mode: str, target) -> bool:
    """Whether results over tolerance fail. Not in fast (OpenCL C 1.2 s6.12.2 and s5.6.4.2
    leave native_* and relaxed math implementation-defined; GLSL's guards-off NaN at
    degenerate input is what the mode asks for), nor in medium on a target whose medium
    sources ask for float16 arithmetic (target.toml medium_arithmetic: GLSL ES mediump, whose
    s4.5.1 bound of 2^-10 relative per operation compounds over a technique's operations,
    which no declaration counts): measured and reported."""
    if mode == "fast":
        return False
    return not (mode == "medium" and target.options.get("medium_arithmetic"))


def arithmetic(target, mode: str) -> str:
    """What the target's sources compute in: float32, or (medium, where the target's sources
    ask for it) its medium_arithmetic."""
    return (target.options.get("medium_arithmetic") if mode == "medium" else None) or "float32"


def manifest(mode: str, targets) -> dict:
    """The manifest's "precision" entry: what a host must do to run the pack's sources as
    validated (build options per target, storage)."""
    return {"mode": mode, "defines": defines(mode), "storage": STORAGE[mode],
            "arithmetic": {t.name: arithmetic(t, mode) for t in targets},
            "build_options": {t.name: build_options(t, mode) for t in targets
                              if build_options(t, mode)}}
