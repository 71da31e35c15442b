"""Numerical stress: every technique on its declared domain and on degenerate G-buffers, on
every backend, against its float64 reference (`shadergen stress`, docs/validation.md)."""
from __future__ import annotations

from dataclasses import dataclass, field

from .engine import Failure, TechniqueResult, stress_technique

__all__ = ["Failure", "StressReport", "TechniqueResult", "stress_scene", "stress_techniques",
           "stress_technique"]


@dataclass
class StressReport:
    what: str
    seed: int
    results: list[TechniqueResult] = field(default_factory=list)
    seconds: float = 0.0
    precision: str = "high"

    @property
    def ok(self) -> bool:
        return all(r.ok for r in self.results)

    @property
    def failures(self) -> list[Failure]:
        return [f for r in self.results for f in r.failures]

    @property
    def cases(self) -> int:
        return sum(r.cases for r in self.results)

    @property
    def sets(self) -> int:
        return sum(r.sets for r in self.results)

    def nonfinite(self) -> dict:
        out: dict = {}
        for r in self.results:
            for b, n in r.nonfinite.items():
                out[b] = out.get(b, 0) + n
        return out

    def to_json(self) -> dict:
        return {"what": self.what, "seed": self.seed, "ok": self.ok, "sets": self.sets,
                "precision": self.precision,
                "fast_findings": sum(len(r.fast_findings) for r in self.results),
                "cases": self.cases, "values": sum(r.values for r in self.results),
                "nonfinite": self.nonfinite(), "failures": len(self.failures),
                "seconds": round(self.seconds, 2),
                "results": [r.to_json() for r in self.results]}


def _variants(technique: str, targets: list[str], base: dict) -> dict:
    from ..api import _variant
    from ..render import render_variant
    from ..target import targets as all_targets
    out = {}
    for name in targets:
        if all_targets()[name].emits(technique) and all_targets()[name].runner:
            v = _variant(technique, name, base)
            out[name] = (v, render_variant(v))
    return out


def _defaults(technique: str) -> dict:
    from ..catalog import techniques
    return {n: p.default for n, p in techniques()[technique].params.items()}


def stress_techniques(names: list[str], targets: list[str] | None = None, count: int = 8,
                      seed: int = 0, defines=(), progress=None,
                      precision: str = "high") -> StressReport:
    """Stress each technique of `names` around its defaults on `targets` (default: all), in
    `precision` mode (engine.MODES)."""
    import time

    from ..catalog import techniques
    from ..target import targets as all_targets
    t0 = time.perf_counter()
    rep = StressReport(", ".join(names), seed, precision=precision)
    for n in names:
        base = _defaults(n)
        r = stress_technique(techniques()[n], _variants(n, targets or sorted(all_targets()), base),
                             base, count, seed, defines=tuple(defines), mode=precision)
        rep.results.append(r)
        if progress:
            progress(r)
    rep.seconds = time.perf_counter() - t0
    return rep


def stress_scene(path: str, scene: str | None = None, targets: list[str] | None = None,
                 materials=(), techniques_=(), count: int = 8, seed: int = 0, defines=(),
                 progress=None, precision: str | None = None) -> StressReport:
    """Stress every (material, slot) of a .sg file's scene around the material's values, on
    the scene's targets (less those `targets` leaves out), in `precision` mode (default: the
    scene's `precision` setting)."""
    import time

    from ..dsl import check_file
    from ..plan import make_plan, select
    from ..target import checked_targets
    t0 = time.perf_counter()
    prog = check_file(path)
    sc = prog.scene(scene)
    plan = make_plan(sc, checked_targets(targets))
    plan.variants = select(plan.variants, materials, techniques_)
    precision = precision or sc.settings.get("precision", "high")
    rep = StressReport(f"scene {sc.name}", seed, precision=precision)
    seen: dict = {}
    for v in plan.variants:
        seen.setdefault((v.material, v.slot), (v, []))[1].append(v.target.name)
    for (material, slot), (v, names) in seen.items():
        base = {n: p.value for n, p in v.params.items()}
        r = stress_technique(v.technique, _variants(v.technique.name, names, base), base,
                             count, seed, where=f"{material}.{slot}", defines=tuple(defines),
                             mode=precision)
        rep.results.append(r)
        if progress:
            progress(r)
    rep.seconds = time.perf_counter() - t0
    return rep
