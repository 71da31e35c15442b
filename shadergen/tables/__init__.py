"""Declared data that templates, references and input generators all read: jitter sample
offsets, d'Eon's Gaussians, dither thresholds, layer patterns. One module per family here,
so a reference never imports input-generation code for them, nor the other way round.

A table registered with @table(name) is a deterministic function of its arguments spelled as
dialect literals; templates call it as `tables.<name>(...)` and pass the result to
const_array, and references and tests call the function it spells, so each table exists in
one place.
"""
from __future__ import annotations

from typing import Callable

TABLES: dict[str, Callable] = {}


def table(name: str):
    def deco(fn):
        if TABLES.get(name, fn) is not fn and TABLES[name].__qualname__ != fn.__qualname__:
            raise RuntimeError(f"table {name!r} is registered twice")
        TABLES[name] = fn
        return fn
    return deco


_LOADED: list[bool] = []


def all_tables() -> dict[str, Callable]:
    """Every registered table (each module of this package registers its own; imported
    once a process: every rendered variant asks)."""
    if not _LOADED:
        import importlib
        import pkgutil
        for m in pkgutil.iter_modules(__path__):
            importlib.import_module(f"{__name__}.{m.name}")
        _LOADED.append(True)
    return TABLES
