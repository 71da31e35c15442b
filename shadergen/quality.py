"""`auto` quality knobs: the plan sets each to the cheapest setting that meets its budget.

A knob written `taps: auto(1e-2)` (or `auto`, taking the scene's `error_budget`) is resolved
from two things that never depend on the machine building the pack:

- the error of each declared setting (and the truth) against the truth setting, computed by
  the technique's float64 reference on its validation inputs at the scene's resolution
  (seed 0): max_abs over every output channel, the measure `error_budget` uses;
- the run time of each setting in the committed cost table of the scene's `cost_table`
  (default: cpu; shadergen/costs), summed over the scene's targets the table measured.

The truth is always a candidate (its error is 0), so a budget no cheaper setting meets gives
the truth. Ties in cost go to the smaller error. `check --plan` prints each choice and why.
"""
from __future__ import annotations

import functools
import json
from dataclasses import dataclass

from . import costs, ir
from .catalog import techniques
from .errors import fail


@dataclass(frozen=True)
class Choice:
    material: str
    slot: str
    knob: str
    value: object
    budget: float
    error: float                 # float64 max_abs against the truth
    cost_ms: float
    table: str                   # the cost table's device class
    candidates: tuple            # (value, error, cost_ms) of every setting considered

    @property
    def why(self) -> str:
        return (f"{self.knob} = {self.value}: the cheapest setting ({self.cost_ms:.3g} ms in "
                f"cost table {self.table}) whose float64 error {self.error:.3g} is within the "
                f"budget {self.budget:g}")

    def to_json(self) -> dict:
        return {"material": self.material, "slot": self.slot, "knob": self.knob,
                "value": self.value, "budget": self.budget, "error": self.error,
                "cost_ms": self.cost_ms, "cost_table": self.table, "why": self.why,
                "candidates": [{"value": v, "error": e, "cost_ms": c}
                               for v, e, c in self.candidates]}


@functools.lru_cache(maxsize=256)
def setting_errors(technique: str, knob: str, params_json: str,
                   size: tuple[int, int]) -> tuple[tuple[object, float], ...]:
    """(setting, max_abs against the truth) for the truth and every declared setting."""
    from .inputs import make_inputs
    from .metrics import compare
    from .reference import REFERENCES
    t = techniques()[technique]
    q, params = t.quality[knob], json.loads(params_json)
    inputs = make_inputs(t.inputs, size, 0)
    truth = REFERENCES[technique](inputs, params | {knob: q.truth})
    out = []
    for value in sorted(set(q.values) | {q.truth}):
        got = REFERENCES[technique](inputs, params | {knob: value})
        out.append((value, max(compare(got[o.name], truth[o.name], 1.0, o.channels).max_abs
                               for o in t.outputs.values())))
    return tuple(out)


def table_name(scene: ir.Scene) -> str:
    return scene.settings.get("cost_table", costs.DEFAULT_CLASS)


def resolve(scene: ir.Scene) -> list[Choice]:
    """Set every `auto` knob of the scene's materials (in place) and say why."""
    choices = []
    for m in scene.materials:
        for u in m.uses:
            for pv in sorted((p for p in u.params.values() if p.auto), key=lambda p: p.name):
                choices.append(_resolve(scene, m, u, pv))
    return choices


def _resolve(scene: ir.Scene, m: ir.Material, u: ir.TechniqueUse, pv: ir.ParamValue) -> Choice:
    t = techniques()[u.technique]
    budget = pv.auto.budget if pv.auto.budget is not None else scene.settings.get("error_budget")
    if budget is None:
        raise fail(f"{m.name}.{u.slot}: `{pv.name}: auto` needs an error budget",
                   pv.auto.span, hint="write auto(BUDGET), or set the scene's "
                   "`error_budget = ...`", code="E-auto")
    # the other parameters as the use sets them; other auto knobs at their truth
    others = {n: (t.quality[n].truth if p.auto else p.value) for n, p in u.params.items()}
    errors = setting_errors(t.name, pv.name, json.dumps(others, sort_keys=True),
                            tuple(scene.resolution))
    name = table_name(scene)
    measured = costs.load(name).get("costs", {}).get(t.name, {}).get(pv.name, {})
    cands = []
    for value, err in errors:
        per_target = measured.get(costs.key(value), {})
        ts = [per_target[tg] for tg in scene.targets if tg in per_target]
        if not ts:
            raise fail(f"{m.name}.{u.slot}: cost table {name} has no time for {t.name} "
                       f"{pv.name} = {value} on {', '.join(scene.targets)}", pv.auto.span,
                       hint=f"measure it: shadergen bench --technique {t.name} --knob "
                       f"{pv.name} --write-costs {name}", code="E-auto")
        cands.append((value, err, float(sum(ts))))
    ok = [c for c in cands if c[1] <= budget]
    value, err, cost = min(ok, key=lambda c: (c[2], c[1]))
    pv.value = value
    return Choice(m.name, u.slot, pv.name, value, float(budget), err, cost, name, tuple(cands))
