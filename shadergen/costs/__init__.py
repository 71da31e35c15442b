"""Cost tables: the measured run time of each quality-knob setting, per device class.

`shadergen bench --write-costs CLASS` writes ``shadergen/costs/CLASS.json`` (merged into what
is there, one technique and knob at a time); the project commits them. The plan reads them
to resolve `auto` knobs (shadergen/quality.py) and never measures: the same scene and the
same table give the same pack, and the table is in the build's depfile.

Layout: {"device_class", "size": [w, h], "devices": {target: description},
"costs": {technique: {knob: {value (as JSON text): {target: median ms}}}}}.
"""
from __future__ import annotations

import json
from pathlib import Path

DEFAULT_CLASS = "cpu"


def folder() -> Path:
    return Path(__file__).parent


def names() -> list[str]:
    return sorted(p.stem for p in folder().glob("*.json"))


def path(device_class: str) -> Path:
    return folder() / f"{device_class}.json"


def load(device_class: str) -> dict:
    p = path(device_class)
    return json.loads(p.read_text(encoding="utf-8")) if p.is_file() else \
        {"device_class": device_class, "devices": {}, "costs": {}}


def key(value) -> str:
    """A setting as the table spells it (JSON text: 12, true, 0.5)."""
    return json.dumps(value)


def merged(table: dict, size, devices: dict, costs: dict) -> dict:
    """`table` with the technique/knob entries of `costs` replaced (others kept)."""
    out = {"device_class": table["device_class"], "size": list(size),
           "devices": dict(sorted((table.get("devices", {}) | devices).items())),
           "costs": {k: dict(v) for k, v in table.get("costs", {}).items()}}
    for tech, knobs in costs.items():
        out["costs"].setdefault(tech, {}).update(knobs)
    return out


def dumps(table: dict) -> str:
    return json.dumps(table, indent=1, sort_keys=True) + "\n"
