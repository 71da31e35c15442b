"""Independent numpy float64 references, one function per technique, written from the formulas
in TECHNIQUES.md and the cited sources -- never from the templates.

Each technique's reference is ``techniques/<name>/reference.py`` (registered with
@reference(name)); this package holds the registry and the helpers several references share
(texture sampling, pixels, optics). A reference never imports input-generation code: tables
both sides read are declared in shadergen.tables.

A reference takes ``inputs`` (name -> (H, W, 4) array) and ``params`` (name -> value, with
uniforms at their values) and returns output name -> (H, W, 4) float64 array.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

REFERENCES: dict[str, Callable[[dict, dict], dict[str, np.ndarray]]] = {}


def reference(name: str):
    def deco(fn):
        REFERENCES[name] = fn
        return fn
    return deco


# The dialect's safe_normalize (targets/_shared/guards.j2, SG_NORM2_MIN): a vector with
# |v|^2 <= NORM2_MIN (a sky pixel's zero normal, a denormal, a light at the shaded point)
# normalises to the zero vector; the technique's formula then gives its neutral value.
NORM2_MIN = 1e-12


def normalize(v: np.ndarray) -> np.ndarray:
    v = np.asarray(v, np.float64)
    n2 = np.sum(v * v, axis=-1, keepdims=True)
    ok = n2 > NORM2_MIN
    return np.where(ok, v / np.sqrt(np.where(ok, n2, 1.0)), 0.0 * v)


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.sum(a * b, axis=-1)


def rgba(rgb: np.ndarray, a: float = 1.0) -> np.ndarray:
    return np.concatenate([rgb, np.full(rgb.shape[:-1] + (1,), a)], -1)


def _import_all() -> None:
    """Import every module of this package, then every technique folder's reference.py: each
    registers its references."""
    import importlib
    import pkgutil

    from ..resources import import_folder_modules, techniques_root
    for m in pkgutil.iter_modules(__path__):
        importlib.import_module(f"{__name__}.{m.name}")
    import_folder_modules("shadergen.techniques", techniques_root(), "reference")


_import_all()
