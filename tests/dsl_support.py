"""What the DSL tests share: the case folders and a catalogue with the fake techniques of
tests/dsl_cases/techniques (importable because pyproject.toml puts tests/ on pytest's path)."""
from __future__ import annotations

import dataclasses
from pathlib import Path

from shadergen.catalog import _load, techniques

CASES = Path(__file__).parent / "dsl_cases"
ROOT = Path(__file__).resolve().parents[1]


def fake_catalog() -> dict:
    """The real catalogue plus tests/dsl_cases/techniques; fake_sss.strength is required."""
    cat = dict(techniques())
    for d in sorted((CASES / "techniques").iterdir()):
        t = _load(d)
        cat[t.name] = t
    sss = cat["fake_sss"]
    params = dict(sss.params)
    params["strength"] = dataclasses.replace(params["strength"], default=None)
    cat["fake_sss"] = dataclasses.replace(sss, params=params)
    return cat


CAT = fake_catalog()
