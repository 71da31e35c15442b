"""Stress cases: parameter sets over the declared ranges, and the degenerate texels planted
into one image per set (many cases, one dispatch).

A parameter set holds every parameter. The uniform ones are drawn over their declared ranges
(with the ends forced in turn), so they all run through one compiled program; the constants
(exponents, tap counts, switches) take their default and, one at a time, each end of their
range: each of those is one more program. Set i of seed S is drawn from
numpy.random.default_rng([S, crc32(technique), i]): `--seed S` reproduces every set.

Each planted case is a 2x2 block (so a quad derivative sees one value), laid out from the
image's corners and borders inward (the borders of every tap pattern), each at its own block.
"""
from __future__ import annotations

import zlib
from dataclasses import dataclass

import numpy as np

from ..catalog import PARAM_COMPONENTS, Param, Technique
from ..inputs import quantize
from ..received import as_float32
from .domain import ROLES, TINY, Domain, texel


@dataclass
class Plant:
    """One planted case: `label` says what it is; `block` its (x, y) pixel (top-left)."""
    label: str
    input: str
    block: tuple[int, int]
    value: object = None          # a texel (domain.texel) or None: computed by `aim`
    aim: tuple | None = None      # (kind, point param[, second point]) for aimed normals


def _component_draw(rng, p: Param, n: int, end: int | None):
    lo, hi = p.range if p.range else (0.0, 1.0)
    if p.type == "bool":
        return bool(rng.integers(2)) if end is None else bool(end)
    if p.type == "int":
        return int(rng.integers(int(lo), int(hi) + 1)) if end is None else int((lo, hi)[end])
    vals = rng.uniform(lo, hi, n) if end is None else np.full(n, (lo, hi)[end])
    # the float32 values a uniform carries: the reference must see what the GPU sees (a
    # position planted at a drawn light is then exactly at it on every side)
    out = [float(np.float32(v)) for v in vals]
    return out[0] if n == 1 else out


def draw(t: Technique, base: dict, rng, index: int) -> dict:
    """Parameter set `index` >= 1: every uniform parameter drawn over its declared range;
    sets 1 and 2 put them all at the low and the high end (an edge of the whole domain)."""
    out = dict(base)
    end = {1: 0, 2: 1}.get(index)
    for name, p in sorted(t.params.items()):
        if p.uniform and p.type in PARAM_COMPONENTS:
            out[name] = _component_draw(rng, p, PARAM_COMPONENTS[p.type], end)
    return out


def constant_edges(t: Technique, base: dict) -> list[tuple[str, dict]]:
    """(label, params) for each end of each constant's range (bools: the other value)."""
    out = []
    for name, p in sorted(t.params.items()):
        if p.uniform or p.type not in PARAM_COMPONENTS:
            continue
        if p.type == "bool":
            out.append((f"{name}={not base[name]}", {**base, name: not base[name]}))
            continue
        if not p.range:
            continue
        n = PARAM_COMPONENTS[p.type]
        for end in (0, 1):
            v = p.range[end]
            v = int(v) if p.type == "int" else float(v)
            value = v if n == 1 else [v] * n
            if value != base[name]:
                out.append((f"{name}={v:g}", {**base, name: value}))
    return out


def param_sets(t: Technique, base: dict, domain: Domain, count: int, seed: int):
    """[(label, params)]: the base, the declared cases, the constants' edges, then `count`
    drawn sets (on the base's constants); float components as float32 (as_float32)."""
    base = as_float32(t, base)
    sets = [("base", dict(base))]
    sets += [(f"declared {i}", as_float32(t, {**base, **c})) for i, c in enumerate(domain.cases)]
    sets += [(f"edge {lab}", p) for lab, p in constant_edges(t, base)]
    for i in range(1, count + 1):
        rng = np.random.default_rng([seed, zlib.crc32(t.name.encode()), i])
        sets.append((f"random {i}", draw(t, base, rng, i)))
    return sets


def _blocks(w: int, h: int):
    """Block origins: the four corners, the border midpoints, then the interior row by row."""
    xs, ys = range(0, w - 1, 2), range(0, h - 1, 2)
    first = [(0, 0), (w - 2, 0), (0, h - 2), (w - 2, h - 2), (w // 2 & ~1, 0),
             (0, h // 2 & ~1), (w - 2, h // 2 & ~1), (w // 2 & ~1, h - 2)]
    seen = set()
    for b in first + [(x, y) for y in ys for x in xs]:
        if b not in seen and b[0] >= 0 and b[1] >= 0:
            seen.add(b)
            yield b


def plants(t: Technique, domain: Domain, size: tuple[int, int]) -> list[Plant]:
    """Every planted case of t at `size`, each at its own 2x2 block."""
    todo: list[tuple[str, str, object, tuple | None]] = []
    for name, role in domain.roles.items():
        todo += [(f"{name} {role} {_fmt(v)}", name, v, None) for v in ROLES[role]]
        if role == "normal":
            for a in domain.aims:
                todo += [(f"{name} {k} {a}", name, None, (k, a))
                         for k in ("toward", "away", "grazing", "grazing+", "grazing-")]
            if domain.lights and domain.eyes:
                todo.append((f"{name} half {domain.lights[0]}+{domain.eyes[0]}", name, None,
                             ("half", domain.lights[0], domain.eyes[0])))
        if role == "position":
            todo += [(f"{name} at {a}", name, None, ("at", a)) for a in domain.aims]
    for name, vals in domain.values.items():
        todo += [(f"{name} = {_fmt(v)}", name, v, None) for v in vals]
    blocks = _blocks(*size)
    out = []
    for label, name, value, aim in todo:
        b = next(blocks, None)
        if b is None:
            raise ValueError(f"{t.name}: {len(todo)} stress cases do not fit {size[0]}x{size[1]}")
        if name in domain.mask and value is not None and not np.isscalar(value):
            value = tuple(value[:3]) + (domain.mask[name],)
        out.append(Plant(label, name, b, value, aim))
    return out


def _fmt(v) -> str:
    return f"{v:g}" if np.isscalar(v) else "(" + ", ".join(
        "_" if c is None else f"{c:g}" for c in v) + ")"


def _unit(v):
    n = np.linalg.norm(v)
    return v / n if n > 0 else v


def plant_inputs(t: Technique, domain: Domain, inputs: dict, params: dict,
                 cases: list[Plant]) -> dict:
    """Copies of `inputs` with every case planted for `params` (aimed normals and positions
    at a point depend on the set), quantized to each input's declared format."""
    out = {k: np.array(v, np.float64) for k, v in inputs.items()}
    pos_input = next((n for n, r in domain.roles.items() if r == "position"), None)
    for c in cases:
        spec = t.inputs[c.input]
        arr = out[c.input]
        x0, y0 = (int(c.block[0] * spec.scale), int(c.block[1] * spec.scale))
        for dy in (0, 1):
            for dx in (0, 1):
                y, x = min(y0 + dy, arr.shape[0] - 1), min(x0 + dx, arr.shape[1] - 1)
                arr[y, x] = _texel(c, arr[y, x], params, out, pos_input, x, y,
                                   domain.mask.get(c.input))
    return {k: quantize(v, t.inputs[k].format) for k, v in out.items()}


def _texel(c: Plant, base, params, arrays, pos_input, x, y, mask=None):
    if c.aim is None:
        return texel(c.value, base)
    kind = c.aim[0]
    point = np.asarray(params[c.aim[1]], np.float64)
    if kind == "at":
        return texel(tuple(point), base)
    p = arrays[pos_input][y, x, :3] if pos_input else np.zeros(3)
    d = _unit(point - p)
    if kind == "half":
        d = _unit(d + _unit(np.asarray(params[c.aim[2]], np.float64) - p))
    perp = _unit(np.cross(d, [0.0, 0.0, 1.0] if abs(d[2]) < 0.9 else [1.0, 0.0, 0.0]))
    n = {"toward": d, "half": d, "away": -d, "grazing": perp,
         "grazing+": _unit(perp + TINY * d), "grazing-": _unit(perp - TINY * d)}[kind]
    return texel(tuple(n) + ((mask,) if mask is not None else ()), base)
