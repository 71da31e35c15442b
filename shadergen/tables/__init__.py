"""Declared data that templates, references and input generators all read: jitter sample
offsets, d'Eon's Gaussians, dither thresholds, layer patterns. One module per family here,
so a reference never imports input-generation code for them, nor the other way round.

A table registered with @table(name) is a deterministic function of its arguments spelled as
dialect literals; templates call it as `tables.<name>(...)` and pass the result to
const_array, and references and tests call the function it spells, so each table exists in
one place.
"""
from __future__ import annotations

import functools
import importlib
import re
from pathlib import Path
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
        import pkgutil
        for m in pkgutil.iter_modules(__path__):
            importlib.import_module(f"{__name__}.{m.name}")
        _LOADED.append(True)
    return TABLES


@functools.cache
def _owners() -> dict[str, str]:
    """Table name -> the module of this package that registers it, read from the sources
    (`@table("name")`) without importing them."""
    out = {}
    for f in sorted(Path(__file__).parent.glob("[!_]*.py")):
        for name in re.findall(r"""@table\(\s*["']([^"']+)["']""", f.read_text("utf-8")):
            out.setdefault(name, f.stem)
    return out


class _OnDemand:
    """all_tables() as templates read it (`tables.<name>`): a table's module is imported
    when a template first asks for one of its tables. Most programs use none, and the
    tables import numpy, which a build otherwise does without."""

    def __getattr__(self, name: str) -> Callable:
        if name.startswith("__"):
            raise AttributeError(name)
        if name not in TABLES and name in _owners():
            importlib.import_module(f"{__name__}.{_owners()[name]}")
        try:
            return TABLES[name]
        except KeyError:
            raise AttributeError(name) from None

    def __getitem__(self, name: str) -> Callable:
        try:
            return self.__getattr__(name)
        except AttributeError:
            raise KeyError(name) from None


ON_DEMAND = _OnDemand()
