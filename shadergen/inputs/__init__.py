"""Deterministic procedural inputs (G-buffers, maps), one generator per input kind.

A generator only one technique uses lives in ``techniques/<name>/inputs.py``; the scenes and
maps several techniques share are the modules of this package (gbuffer.py: the generic
G-buffer scenes, docs/validation.md lists them). Each registers with @generator(kind), the
kind being what technique.toml's inputs name. Input generation never imports a reference:
tables both sides read are declared in shadergen.tables.

Arrays are (height, width, 4) float32, row 0 = pixel y 0 (GL's bottom row, OpenCL's first
row: the runners upload them unflipped on both). Inputs declared 8-bit or half-float are
quantized here, once, so every backend and the reference see identical values.
"""
from __future__ import annotations

import zlib
from collections import OrderedDict
from typing import Callable

import numpy as np

from ..catalog import Input

GENERATORS: dict[str, Callable[[int, int, np.random.Generator], np.ndarray]] = {}
# kind -> the reduction its generator declares (see generator); kinds not here have none
REDUCTIONS: dict[str, str] = {}

FORMATS = ("float32", "float16", "unorm8")


def generator(kind: str, reduce: str | None = None):
    """Register `fn(width, height, rng) -> (height, width, 4)` as the generator of `kind`.
    A kind has one generator: registering it twice is an error, not a silent override.

    reduce="mean" declares an input of this kind to be the box mean of the generator's values
    at the output's resolution (a blurred, reduced buffer): make_inputs calls it at n times
    the input's size, n = 1 / the input's declared scale (an integer), and averages each n x n
    block. The generator never assumes a scale: it returns its values at the size it is given."""
    if reduce not in (None, "mean"):
        raise ValueError(f"input kind {kind!r}: unknown reduction {reduce!r} (mean)")

    def deco(fn):
        old = GENERATORS.get(kind)
        if old is not None and (old.__module__, old.__qualname__) != (fn.__module__,
                                                                      fn.__qualname__):
            raise RuntimeError(f"input kind {kind!r} is registered twice: "
                               f"{old.__module__}.{old.__qualname__} and "
                               f"{fn.__module__}.{fn.__qualname__}")
        GENERATORS[kind] = fn
        if reduce:
            REDUCTIONS[kind] = reduce
        return fn
    return deco


def rgba(rgb: np.ndarray, a: float | np.ndarray = 1.0) -> np.ndarray:
    """(H, W, 3) plus an alpha (scalar or (H, W)) -> the (H, W, 4) float32 every input is."""
    a = np.broadcast_to(np.asarray(a, np.float64), rgb.shape[:2])
    return np.concatenate([rgb, a[..., None]], -1).astype(np.float32)


def quantize(a: np.ndarray, fmt: str) -> np.ndarray:
    """The values an engine storing `a` in `fmt` would read back, as float32: unorm8 rounds
    to k/255 after clamping to [0, 1]; float16 rounds to nearest half (IEEE)."""
    if fmt == "float32":
        return a.astype(np.float32)
    if fmt == "float16":
        return a.astype(np.float16).astype(np.float32)
    if fmt == "unorm8":
        return (np.round(np.clip(a, 0.0, 1.0) * 255.0) / 255.0).astype(np.float32)
    raise ValueError(f"unknown input format {fmt!r} (one of {', '.join(FORMATS)})")


def input_size(spec: Input, size: tuple[int, int]) -> tuple[int, int]:
    """(width, height) of an input declared at `spec.scale` of an output of `size`."""
    w, h = size
    return max(1, round(w * spec.scale)), max(1, round(h * spec.scale))


# Generated arrays by (kind, format, width, height, seed): a scene's materials share most
# inputs, and at 1024x1024 generating them was most of validation's CPU time. Bounded, and
# read-only, so a cached array cannot be changed behind a later case's back.
_CACHE: OrderedDict[tuple, np.ndarray] = OrderedDict()
_CACHE_BYTES = 1 << 30


def _generate(kind: str, fmt: str, sw: int, sh: int, seed: int, n: int = 1) -> np.ndarray:
    """The (sh, sw, 4) input of `kind`; n > 1 for a reduced kind: generated at n times that
    size, then the mean of each n x n block."""
    key = (kind, fmt, sw, sh, seed, n)
    if key in _CACHE:
        _CACHE.move_to_end(key)
        return _CACHE[key]
    fn = GENERATORS[kind]
    rng = np.random.default_rng([seed, zlib.crc32(kind.encode())])
    arr = np.asarray(fn(sw * n, sh * n, rng))
    if arr.shape != (sh * n, sw * n, 4):
        raise ValueError(f"generator {kind!r} returned shape {arr.shape}, "
                         f"expected {(sh * n, sw * n, 4)}")
    if n > 1:
        arr = arr.astype(np.float64).reshape(sh, n, sw, n, 4).mean(axis=(1, 3))
        arr = arr.astype(np.float32)
    arr = quantize(arr, fmt)
    arr.flags.writeable = False
    _CACHE[key] = arr
    while sum(a.nbytes for a in _CACHE.values()) > _CACHE_BYTES and len(_CACHE) > 1:
        _CACHE.popitem(last=False)
    return arr


def make_inputs(specs: dict[str, Input], size: tuple[int, int],
                seed: int = 0) -> dict[str, np.ndarray]:
    """One array per declared input; each kind's stream is seeded by (seed, crc32(kind)) so
    adding an input never changes another's values, and two inputs of one kind are equal.
    The arrays are read-only (shared through a cache): copy one to change it."""
    out = {}
    for name, spec in specs.items():
        if spec.kind not in GENERATORS:
            raise KeyError(f"input {name!r}: no generator for kind {spec.kind!r} "
                           f"(register one with @generator in shadergen/inputs/)")
        n = 1
        if spec.kind in REDUCTIONS:              # the box mean of the output-resolution values
            n = round(1.0 / spec.scale)
            if n < 1 or abs(n * spec.scale - 1.0) > 1e-9:
                raise ValueError(f"input {name!r}: kind {spec.kind!r} is reduced by a mean "
                                 f"over n x n texels: its scale must be 1/n, not {spec.scale:g}")
        out[name] = _generate(spec.kind, spec.format, *input_size(spec, size), seed, n)
    return out


def _import_all() -> None:
    import importlib
    import pkgutil

    from ..resources import import_folder_modules, techniques_root
    for m in pkgutil.iter_modules(__path__):
        importlib.import_module(f"{__name__}.{m.name}")
    import_folder_modules("shadergen.techniques", techniques_root(), "inputs")


_import_all()
