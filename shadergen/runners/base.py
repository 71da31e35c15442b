"""The runner interface shared by every backend, and how a device is named.

A device spec is ``"[name][:index]"``: for GLSL the moderngl context backend and EGL device
index (``egl``, ``egl:1``, ``:1``), for OpenCL a platform-name substring and a device index
(``pocl``, ``nvidia:0``). It comes from ``--device TARGET=SPEC`` on the command line or the
``device`` argument of the API; unset parts fall back to the runner's environment variables.
"""
from __future__ import annotations

import os
import re

from dataclasses import dataclass, field

import numpy as np


# defined without numpy, for the build's compiled forms (shadergen.binaries)
from ..backend_errors import BackendUnavailable, CompileError  # noqa: E402,F401


@dataclass
class RunRequest:
    source: str
    entry: str
    size: tuple[int, int]                                  # (width, height)
    textures: dict[str, np.ndarray]      # name -> (H, W, 4) float32, in declaration order
    filters: dict[str, str] = field(default_factory=dict)  # name -> "nearest" | "linear"
    uniforms: dict[str, tuple[str, object]] = field(default_factory=dict)  # name -> (type, value)
    outputs: list[str] = field(default_factory=list)       # each an RGBA float32 target
    options: list[str] = field(default_factory=list)       # compiler options of the target
    stage: str = ""      # "frag" | "comp" | "kernel"; "" = the runner tells from the source
    defines: list[str] = field(default_factory=list)       # preprocessor names to define
    # the compiled form the pack ships beside `source` (target.toml [binary]: SPIR-V), which
    # a runner of such a target executes; None: none shipped (the runner compiles `source`)
    binary: bytes | None = None
    # name -> how the texture is stored: float32 (default) | float16 | unorm8. The values are
    # already representable (inputs.quantize); a runner that stores each in its format
    # (Runner.stores_formats) filters it as an engine's texture of that format is filtered
    formats: dict[str, str] = field(default_factory=dict)


def stored(arr: np.ndarray, fmt: str) -> np.ndarray:
    """`arr` (float32, already quantized to `fmt`) as the array a texture of `fmt` holds:
    uint8 codes for unorm8, float16, float32 -- exact, no rounding happens here."""
    if fmt == "unorm8":
        return np.ascontiguousarray(np.round(np.asarray(arr, np.float64) * 255.0), np.uint8)
    return np.ascontiguousarray(arr, np.float16 if fmt == "float16" else np.float32)


# Where the linear-filter probe samples: texel coordinate fractions strictly inside (0, 1),
# none on a multiple of 1/2^16, so a quantized filter shows as weights on a coarse grid.
PROBE_N = 4096


def probe_fractions() -> np.ndarray:
    return (np.arange(PROBE_N, dtype=np.float64) + 0.37) / PROBE_N


def subtexel_bits(fractions: np.ndarray, weights: np.ndarray) -> int | None:
    """The sub-texel precision of a linear filter from its weights at known fractions: None
    where it filters with float weights (|w - f| within float32 rounding), else the fewest
    bits b such that every weight is a multiple of 2^-b (Vulkan's subTexelPrecisionBits), or
    0 where the weights are off the fractions but on no such grid (precision unknown: like a
    quantizing filter, its hardware form is measured, not gated)."""
    if np.max(np.abs(weights - fractions)) < 1e-6:
        return None
    for b in range(1, 17):
        scaled = weights * 2.0 ** b
        if np.max(np.abs(scaled - np.round(scaled))) < 1e-3:
            return b
    return 0


def parse_device(spec: str | None) -> tuple[str | None, int | None]:
    """``"name:index"`` -> (name or None, index or None); ``None`` -> (None, None)."""
    if not spec:
        return None, None
    name, sep, index = spec.rpartition(":")
    if not sep:                      # no colon: a bare index or a bare name
        return (None, int(spec)) if is_index(spec) else (spec, None)
    if not is_index(index):
        raise BackendUnavailable(f"device spec {spec!r}: expected NAME[:INDEX], INDEX in "
                                 f"ASCII digits")
    return name or None, int(index)


def is_index(text: str) -> bool:
    """ASCII digits only: str.isdigit() also takes '²' (which int() refuses) and '٣' (which
    int() reads as 3)."""
    return text.isascii() and text.isdigit()


def env_index(variable: str) -> int | None:
    """A device index from the environment: None when unset; a non-negative integer, else
    the backend cannot start (with the reason), never a silent pick by negative indexing."""
    value = os.environ.get(variable, "")
    if not value:
        return None
    if not is_index(value):
        raise BackendUnavailable(f"{variable}={value!r} is not a device index (0, 1, ...)")
    return int(value)


# The device indexes runners read from the environment (targets/*/runner.py)
DEVICE_VARIABLES = ("SHADERGEN_GL_DEVICE", "SHADERGEN_CL_DEVICE")


def check_device_variables() -> None:
    """Refuse a malformed device index in the environment as bad input, up front (a runner
    would only skip its backend with the reason)."""
    from ..errors import fail
    for v in DEVICE_VARIABLES:
        try:
            env_index(v)
        except BackendUnavailable as e:
            raise fail(str(e), hint=f"set {v} to a device index in ASCII digits, or unset it",
                       code="E-device")



def copy_texels(size: tuple[int, int]):
    """The bandwidth probe's input (Runner.copy_request): every texel value distinct, so a
    copy that drops or moves a texel shows."""
    w, h = size
    return np.arange(w * h * 4, dtype=np.float32).reshape(h, w, 4) / (w * h * 4)


@dataclass
class PassTimes:
    """Seconds of repeated runs of one pass alone (no upload or read-back), after warm-up.

    `method` says how: "wall-minus-empty" (CPU drivers: draw/dispatch + finish, wall clock;
    `empty` holds the same for an empty pass of the same size and outputs, whose median the
    benchmark subtracts), "timer-query" (GL TIME_ELAPSED), "profiling-events" (OpenCL event
    start/end) or "timestamps" (Vulkan vkCmdWriteTimestamp around the pass), where `empty`
    is empty: the device clock times the shader alone; "wall-vertex" (a geometry pass's
    vertex program: each sample a whole run(), upload and read-back of the vertex buffers
    included, `empty` empty -- an upper bound on the vertex work, docs/geometry.md)."""
    samples: list[float]
    empty: list[float]
    method: str


def wall_vertex_times(runner, req: RunRequest, repeat: int, warmup: int) -> PassTimes:
    """PassTimes of a vertex program: whole runs on the wall clock (see PassTimes)."""
    import time
    for _ in range(warmup):
        runner.run(req)
    samples = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        runner.run(req)
        samples.append(time.perf_counter() - t0)
    return PassTimes(samples, [], "wall-vertex")


class Runner:
    name = "base"

    def describe(self) -> str:
        """The device/driver this runner executes on, for reports."""
        raise NotImplementedError

    def run(self, req: RunRequest) -> dict[str, np.ndarray]:
        """Execute; return output name -> (H, W, 4) float32 with row 0 = pixel y 0."""
        raise NotImplementedError

    # Does run() store each texture in its RunRequest.formats format (else all float32)?
    stores_formats = False

    def filter_weights(self, fmt: str = "float32") -> np.ndarray:
        """The weight of texel 1 that this device's linear filter gives between two texels
        at each of probe_fractions() (a 2x1 texture of `fmt` holding 0 and 1)."""
        raise NotImplementedError

    def time_pass(self, req: RunRequest, repeat: int, warmup: int = 2) -> PassTimes:
        """Time `req`'s pass alone, `repeat` times after `warmup` untimed runs
        (shadergen/bench); a runner without a pass timer raises BackendUnavailable."""
        raise BackendUnavailable(f"the {self.name} runner has no pass timer (shadergen bench)")

    def copy_request(self, size: tuple[int, int]) -> RunRequest:
        """The bandwidth probe: a pass reading one RGBA float32 texture of `size` texel by
        texel and writing it to one RGBA float32 output (2 * w * h * 16 bytes moved)."""
        raise BackendUnavailable(f"the {self.name} runner has no pass timer (shadergen bench)")

    def subtexel_bits(self, fmt: str = "float32") -> int | None:
        """This device's linear-filter precision for textures of `fmt`, measured once (None:
        float weights). A device may filter formats differently: llvmpipe weighs RGBA8
        textures in 8 bits and float ones in float."""
        fmt = fmt if self.stores_formats else "float32"
        cache = self.__dict__.setdefault("_subtexel_bits", {})
        if fmt not in cache:
            weights = self.filter_weights(fmt) if fmt != "float32" else self.filter_weights()
            cache[fmt] = subtexel_bits(probe_fractions(), weights.astype(np.float64))
        return cache[fmt]


# Defined (with_defines) when a linearly filtering technique runs in its exact-filtering
# form: the preludes' sample_linear is then four fetches with float32 weights.
EXACT_FILTERING = "SG_EXACT_FILTERING"

_VERSION_LINE = re.compile(r"^[ \t]*#[ \t]*version[^\n]*(\n|$)", re.M)


def with_defines(source: str, defines: list[str]) -> str:
    """`source` with `#define NAME` lines after its #version line (GLSL requires #version
    first), or at the top where it has none."""
    if not defines:
        return source
    lines = "".join(f"#define {d}\n" for d in defines)
    m = _VERSION_LINE.search(source)
    if m:                     # comments and blank lines may come before #version
        return source[:m.end()] + lines + source[m.end():]
    return lines + source
