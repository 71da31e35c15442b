"""Error against time: what each setting of a technique's quality knob costs and buys.

A knob is a parameter declared under [quality.<param>] in technique.toml (the values worth
trying and the `truth` setting the others are measured against). For each value the technique
is generated and run on every backend on the validation inputs, timed over repeated runs, and
its output compared with the float64 reference at the truth setting: the error a user accepts
for the time saved. By default every target whose runner can start here is timed (the others
are listed as skipped, with the reason). The reference at the same value is compared too, so
the algorithmic error (fewer taps) and the backend's arithmetic error show apart.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

from .errors import fail
from .metrics import Metrics, compare
from .reference import REFERENCES
from .render import render_variant
from .runners import BackendUnavailable, get_runner
from .target import targets
from .validate import request_for


@dataclass
class TunePoint:
    value: object
    algorithmic: Metrics                                     # reference(value) vs truth
    seconds: dict[str, float] = field(default_factory=dict)  # target -> best run time
    error: dict[str, Metrics] = field(default_factory=dict)  # target -> output vs truth

    def to_json(self) -> dict:
        return {"value": self.value, "algorithmic": self.algorithmic.to_json(),
                "seconds": self.seconds, "error": {k: m.to_json() for k, m in self.error.items()}}


@dataclass
class TuneResult:
    technique: str
    knob: str
    truth: object
    size: tuple[int, int]
    points: list[TunePoint]
    skipped: dict[str, str]

    def to_json(self) -> dict:
        return {"technique": self.technique, "knob": self.knob, "truth": self.truth,
                "size": list(self.size), "skipped": self.skipped,
                "points": [p.to_json() for p in self.points]}


def _best_seconds(runner, req, repeat: int) -> tuple[float, dict]:
    """The fastest of `repeat` runs (after one untimed run that compiles): the least
    disturbed by whatever else the machine does. A run is the whole call: upload, draw or
    dispatch, read back -- the same inputs for every value, so differences are the shader's."""
    out = runner.run(req)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = runner.run(req)
        times.append(time.perf_counter() - t0)
    return min(times), out


def tune(technique: str, knob: str | None = None, values: list | None = None,
         truth=None, size=(256, 256), backends: list[str] | None = None,
         repeat: int = 5, seed: int = 0) -> TuneResult:
    from . import api                          # api imports validate; keep import order flat
    t = api._technique(technique)
    knob = knob or next(iter(t.quality), None)
    if knob is None:
        raise fail(f"{technique} declares no quality knob",
                   hint="techniques with one: " + (", ".join(
                       n for n, x in api.techniques().items() if x.quality) or "none"))
    if knob not in t.params:
        raise fail(f"{technique} has no parameter {knob!r}", hint="parameters: " +
                   ", ".join(t.params))
    q = t.quality.get(knob)
    values = list(values or (q.values if q else []))
    truth = truth if truth is not None else (q.truth if q else None)
    if not values or truth is None:
        raise fail(f"{knob!r} is not a declared quality knob of {technique}: give --values "
                   f"and --truth")
    p = t.params[knob]
    for v in values + [truth]:
        why = p.problem(v)
        if why:
            raise fail(f"{technique}: {why}", code="E-type")
    # every target that emits it (those whose runner cannot start: skipped)
    names = backends or sorted(n for n, tg in targets().items() if tg.emits(technique))
    inputs = api.default_inputs(technique, size, seed)
    defaults = {n: x.default for n, x in t.params.items()}
    truth_ref = REFERENCES[technique](inputs, defaults | {knob: truth})
    channels = {o.name: o.channels for o in t.outputs.values()}
    tol = t.tolerance.max_abs

    def worst(outs: dict) -> Metrics:
        ms = [compare(outs[o], truth_ref[o], tol, c) for o, c in channels.items()]
        return max(ms, key=lambda m: m.max_abs)

    points, skipped = [], {}
    for value in values:
        point = TunePoint(value, worst(REFERENCES[technique](inputs, defaults | {knob: value})))
        for name in names:
            v = api._variant(technique, name, {knob: value})
            try:
                runner = get_runner(v.target.runner)
            except BackendUnavailable as e:
                skipped[name] = str(e)
                continue
            req = request_for(v, render_variant(v), inputs, size)
            point.seconds[name], out = _best_seconds(runner, req, repeat)
            point.error[name] = worst(out)
        points.append(point)
    return TuneResult(technique, knob, truth, tuple(size), points, skipped)


def table(r: TuneResult) -> str:
    names = sorted({n for p in r.points for n in p.seconds})
    head = [f"{r.knob}", "algorithmic rmse", "max"] + \
        [c for n in names for c in (f"{n} ms", f"{n} rmse")]
    rows = [head]
    for p in r.points:
        rows.append([str(p.value), f"{p.algorithmic.rmse:.3g}", f"{p.algorithmic.max_abs:.3g}"]
                    + [c for n in names for c in (f"{p.seconds[n] * 1e3:.2f}",
                                                  f"{p.error[n].rmse:.3g}")])
    widths = [max(len(row[i]) for row in rows) for i in range(len(head))]
    lines = ["  ".join(c.rjust(w) for c, w in zip(row, widths)) for row in rows]
    return "\n".join(lines)


__all__ = ["TunePoint", "TuneResult", "table", "tune"]
