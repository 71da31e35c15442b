"""Strict checks of generated sources, stricter than the runtimes that execute them.

Each target's checker lives in its folder, targets/<t>/strict.py, as
``check(target, source, stage) -> (ok, log)`` (a derived target uses its parent's unless it
holds its own): glslangValidator for GLSL and GLSL ES, two OpenCL C front ends plus a scan
for double arithmetic for OpenCL. This module is the generic driver: it finds the checker
through the target and renders what is checked.

`catalog_variants()` renders every declared technique for every target (all parameters
folded, and once more with every uniform-capable parameter a uniform), so a technique is
checked the moment its folder exists.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass
from pathlib import Path

from . import ir
from .catalog import Technique
from .plan import Variant
from .render import render_source, render_variant
from .target import Target, targets


class ToolMissing(Exception):
    """The checker this target needs is not installed here; str() says which."""


@dataclass
class StrictResult:
    target: str
    what: str          # file name or technique/variant label
    ok: bool
    log: str = ""

    def __str__(self) -> str:
        return f"{self.what} [{self.target}]: {'ok' if self.ok else 'FAILED'}" + \
            ("" if self.ok else "\n" + self.log.strip())


def checker(t: Target):
    """The check function of t's strict checker: ``check(target, source, stage) -> (ok,
    log)`` in targets/<t>/strict.py (or the nearest ancestor's: glsl_es uses glsl's)."""
    module = t.module("strict")
    if module is None:
        raise ToolMissing(f"target {t.name} has no strict checker (targets/{t.folder.name}/"
                          f"strict.py defining check(target, source, stage))")
    return importlib.import_module(module).check


def check_source(t: Target, source: str, what: str = "", stage: str | None = None
                 ) -> StrictResult:
    """Strict-check one finished source of target t; raises ToolMissing."""
    ok, log = checker(t)(t, source, stage)
    return StrictResult(t.name, what, ok, log)


def default_variant(tech: Technique, t: Target, uniforms: bool) -> Variant:
    """A variant with every parameter at its default; uniform where allowed if `uniforms`."""
    params = {n: ir.ParamValue(n, p.type, p.default, uniforms and p.uniform)
              for n, p in tech.params.items()}
    return Variant("strict", tech.slot, tech, t, params)


def catalog_variants(tech: Technique) -> list[Variant]:
    """What the strict check renders for one technique: every target that emits it
    (Target.emits), folded and uniform."""
    out = []
    for t in targets().values():
        if not t.emits(tech.name):
            continue
        out.append(default_variant(tech, t, False))
        if any(p.uniform for p in tech.params.values()):
            out.append(default_variant(tech, t, True))
    return out


def check_forms(t: Target, source: str, what: str, stage: str | None,
                linear: bool) -> StrictResult:
    """check_source, and for a technique that filters linearly its exact-filtering form too
    (the same file with SG_EXACT_FILTERING defined: validation runs both)."""
    r = check_source(t, source, what, stage)
    if linear and r.ok:
        from .runners.base import EXACT_FILTERING, with_defines
        exact = check_source(t, with_defines(source, [EXACT_FILTERING]), what, stage)
        if not exact.ok:
            return StrictResult(t.name, what, False, f"with {EXACT_FILTERING}:\n{exact.log}")
    return r


def check_variant(v: Variant) -> StrictResult:
    label = f"{v.technique.name} ({'uniforms' if v.uniforms else 'folded'})"
    return check_forms(v.target, render_variant(v), label,
                       v.target.stage_for(v.technique.stage), v.technique.filters_linearly)


def check_pack_folder(folder: Path) -> list[StrictResult]:
    """Strict-check every source file of a pack on disk (as shipped), each for its stage."""
    from .geometry_pack import fragment_file
    from .pack import load_pack
    entries = load_pack(folder).entries
    out = [check_forms(e.variant.target, e.source, e.variant.file,
                       e.variant.target.stage_for(e.variant.technique.stage),
                       e.variant.technique.filters_linearly) for e in entries]
    # a geometry pass's fragment program, shipped beside its vertex program
    return out + [check_source(e.variant.target, e.fragment_source, fragment_file(e.variant),
                               "raster") for e in entries if e.fragment_source is not None]


def check_stage(t: Target, body: str, stage: str, textures=(), outputs=("out",),
                uniforms=()) -> StrictResult:
    """Strict-check a bare dialect body in one of t's stages (entry points, prelude);
    `uniforms` as in render_source: (name, parameter type) pairs."""
    src = render_source(t, body, "sg_strict", textures=textures, outputs=outputs, stage=stage,
                        uniforms=uniforms)
    return check_source(t, src, f"<{stage} entry>", stage)


__all__ = ["StrictResult", "ToolMissing", "catalog_variants", "check_forms", "check_pack_folder",
           "check_source", "check_stage", "check_variant", "checker"]
