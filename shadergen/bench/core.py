"""The benchmark: for each technique use, the run time of its pass alone on every backend
against its error, over each quality knob's settings; the bandwidth bound beside each time;
the folded build against the one with every uniformable parameter a uniform.

Errors are max_abs (the measure `error_budget` and `auto` budgets use) and rmse of the
backend's output against the float64 reference at the knob's truth setting (a content knob,
`against = "setting"`: at the setting itself); the reference's own error at each setting
against the truth (`algorithmic`) is beside it. Only ratios within one run mean much
on a shared machine: every figure of a case comes from the same run.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from .. import ir
from ..catalog import Technique, techniques
from ..errors import fail
from ..inputs import make_inputs
from ..metrics import compare
from ..plan import Variant
from ..reference import REFERENCES
from ..render import render_variant
from ..runners import BackendUnavailable, get_runner
from ..stress.engine import MODES as PRECISION_MODES      # high, medium, fast
from ..target import targets as all_targets
from ..validate import request_for
from .measure import Timing, bandwidth, pass_bytes, time_passes
from .pareto import front


@dataclass
class Case:
    """One technique use to benchmark: a scene's material slot, or a technique's defaults."""
    material: str
    slot: str
    technique: Technique
    params: dict                       # name -> value (the use's; defaults filled in)

    @property
    def name(self) -> str:
        return f"{self.material}.{self.slot}"


@dataclass
class Point:
    value: object
    algorithmic: dict                  # {"max_abs", "rmse"}: reference(value) vs truth
    time: dict[str, Timing] = field(default_factory=dict)       # target -> pass alone
    error: dict[str, dict] = field(default_factory=dict)        # target -> {"max_abs","rmse"}
    on_front: dict[str, bool] = field(default_factory=dict)     # target -> on its front

    def to_json(self) -> dict:
        return {"value": self.value, "algorithmic": self.algorithmic,
                "time": {k: t.to_json() for k, t in self.time.items()},
                "error": self.error, "on_front": self.on_front}


@dataclass
class Sweep:
    knob: str
    truth: object
    default: object                    # the use's setting (the shipped default by --technique)
    points: list[Point]
    why_default: str = ""              # [quality.<knob>] default_off_front, where declared
    content: bool = False              # [quality.<knob>] against = "setting"

    def default_on_front(self, target: str) -> bool | None:
        if self.content:           # a content knob's settings are not ranked by cost
            return None
        for p in self.points:
            if p.value == self.default and target in p.on_front:
                return p.on_front[target]
        return None

    def to_json(self) -> dict:
        return {"knob": self.knob, "truth": self.truth, "default": self.default,
                "against": "setting" if self.content else "truth",
                "why_default": self.why_default, "points": [p.to_json() for p in self.points]}


@dataclass
class CaseResult:
    case: Case
    bytes: int                                        # one pass reads + writes, at this size
    folded: dict[str, Timing] = field(default_factory=dict)
    uniform: dict[str, Timing] = field(default_factory=dict)
    uniforms: list[str] = field(default_factory=list)     # the parameters made uniforms
    sweeps: list[Sweep] = field(default_factory=list)

    def to_json(self, bw: dict) -> dict:
        return {"case": self.case.name, "technique": self.case.technique.name,
                "bytes": self.bytes, "uniforms": self.uniforms,
                "folded": {k: t.to_json() | {"bound_ms": self.bytes / bw[k] * 1e3}
                           for k, t in self.folded.items()},
                "uniform": {k: t.to_json() for k, t in self.uniform.items()},
                "sweeps": [s.to_json() for s in self.sweeps]}


@dataclass
class BenchResult:
    size: tuple[int, int]
    repeat: int
    devices: dict[str, str]                       # target -> runner.describe()
    bandwidth: dict[str, float]                   # target -> bytes / s (copy probe)
    cases: list[CaseResult]
    skipped: dict[str, str]                       # target -> why it was not timed
    not_timed: dict[str, str] = field(default_factory=dict)    # case name -> why not

    def to_json(self) -> dict:
        return {"size": list(self.size), "repeat": self.repeat, "devices": self.devices,
                "bandwidth_gb_s": {k: v / 1e9 for k, v in self.bandwidth.items()},
                "skipped": self.skipped, "not_timed": self.not_timed,
                "cases": [c.to_json(self.bandwidth) for c in self.cases]}


def technique_case(name: str) -> Case:
    t = techniques().get(name)
    if t is None:
        raise fail(f"unknown technique {name!r}", hint="see `shadergen list`",
                   code="E-unknown-technique")
    return Case("bench", t.slot, t, {n: p.default for n, p in t.params.items()})


def scene_cases(scene: ir.Scene) -> list[Case]:
    """Every material use of the scene, with its parameters (as planned: auto resolved)."""
    from ..plan import make_plan
    plan = make_plan(scene)
    seen, out = set(), []
    for v in plan.variants:
        if (v.material, v.slot) not in seen:
            seen.add((v.material, v.slot))
            out.append(Case(v.material, v.slot, v.technique,
                            {n: p.value for n, p in v.params.items()}))
    return out


def _variant(case: Case, target: str, params: dict, uniform: bool) -> Variant:
    t = case.technique
    pv = {n: ir.ParamValue(n, p.type, params[n], uniform and p.uniform)
          for n, p in t.params.items()}
    return Variant(case.material, case.slot, t, all_targets()[target], pv)


def _error(outs: dict, ref: dict, t: Technique) -> dict:
    ms = [compare(outs[o.name], ref[o.name], t.tolerance.max_abs, o.channels)
          for o in t.outputs.values()]
    return {"max_abs": max(m.max_abs for m in ms), "rmse": max(m.rmse for m in ms)}


def _knobs(t: Technique, knob: str | None) -> list[str]:
    """The knobs to sweep: the declared ones, then the precision modes (every technique)."""
    if knob is None:
        return list(t.quality) + [PRECISION]
    if knob not in t.quality and knob != PRECISION:
        raise fail(f"{t.name} has no quality knob {knob!r}",
                   hint="its knobs: " + ", ".join(list(t.quality) + [PRECISION]),
                   code="E-knob")
    return [knob]


# The scene precision modes (docs/precision.md, "Precision modes"), timed as a knob of every
# technique: "high" is the folded build; "medium" stores inputs and outputs as float16 (the
# same program: these runners keep float32 textures, so its time is high's and its error is
# the storage's); "fast" defines SG_FAST (guards off) and adds the target's
# fast_build_options. The truth is the float64 reference.
PRECISION = "precision"


def _precision_request(req, v: Variant, mode: str):
    from dataclasses import replace
    from ..inputs import quantize
    if mode == "fast":
        return replace(req, defines=req.defines + ["SG_FAST"], options=req.options + list(
            v.target.options.get("fast_build_options", [])))
    if mode == "medium":
        return replace(req, textures={k: quantize(a, "float16") for k, a in req.textures.items()})
    return req


# A geometry pass (stage "vert", docs/geometry.md) runs its vertex program over a mesh and
# rasterizes; the runners' pass timers time one full-screen pass, so bench says it left it out.
GEOMETRY_NOT_TIMED = ("a geometry pass (vertex program over a mesh, docs/geometry.md): the "
                      "pass timers time full-screen passes only")


def bench(cases: list[Case], size=(128, 128), target_names: list[str] | None = None,
          knob: str | None = None, repeat: int = 7, seed: int = 0,
          progress=None) -> BenchResult:
    """Time and measure every case on every target that can run it with a pass timer."""
    names = target_names or sorted(all_targets())
    runners, skipped, devices, bw = {}, {}, {}, {}
    for n in names:
        try:
            r = get_runner(all_targets()[n].runner)
            bw[n], _ = bandwidth(r, size, repeat)
        except BackendUnavailable as e:
            skipped[n] = str(e)
            continue
        runners[n], devices[n] = r, r.describe()
    results, not_timed = [], {}
    for case in cases:
        t = case.technique
        if t.stage == "vert":
            not_timed[f"{case.name} ({t.name})"] = GEOMETRY_NOT_TIMED
            continue
        if progress:
            progress(case.name)
        inputs = make_inputs(t.inputs, tuple(size), seed)
        emitting = [n for n in runners if all_targets()[n].emits(t.name)]
        res = CaseResult(case, 0, uniforms=sorted(n for n, p in t.params.items() if p.uniform))

        def request(n, params, uniform):
            v = _variant(case, n, params, uniform)
            req = request_for(v, render_variant(v), inputs, tuple(size))
            res.bytes = pass_bytes(req)
            return v, req
        for n in emitting:
            builds = [request(n, case.params, False)[1]] + \
                ([request(n, case.params, True)[1]] if res.uniforms else [])
            timed = time_passes(runners[n], builds, repeat)
            res.folded[n] = timed[0]
            if res.uniforms:
                res.uniform[n] = timed[1]
        for k in _knobs(t, knob):
            if k == PRECISION:
                res.sweeps.append(_precision_sweep(case, emitting, runners, inputs, request,
                                                   repeat))
                continue
            q = t.quality[k]
            truth_ref = REFERENCES[t.name](inputs, case.params | {k: q.truth})
            values = sorted(set(q.values) | {q.truth})
            points = [Point(v, _error(REFERENCES[t.name](inputs, case.params | {k: v}),
                                      truth_ref, t)) for v in values]
            # a content knob's backend error is against the reference at its own setting
            refs = [REFERENCES[t.name](inputs, case.params | {k: v}) if q.content else
                    truth_ref for v in values]
            for n in emitting:
                reqs = [request(n, case.params | {k: v}, False)[1] for v in values]
                for p, ref, req, tm in zip(points, refs, reqs,
                                           time_passes(runners[n], reqs, repeat)):
                    p.time[n] = tm
                    p.error[n] = _error(runners[n].run(req), ref, t)
            res.sweeps.append(Sweep(k, q.truth, case.params[k], points, q.why_default,
                                    q.content))
        for s in res.sweeps:
            for n in emitting:
                marks = front([(p.time[n].median, p.error[n]["max_abs"]) for p in s.points])
                for p, on in zip(s.points, marks):
                    p.on_front[n] = on
        results.append(res)
    for n in names:
        if n in runners and not any(n in c.folded for c in results):
            skipped.setdefault(n, "emits none of these techniques")
    return BenchResult(tuple(size), repeat, devices, bw, results, skipped, not_timed)


def _precision_sweep(case, emitting, runners, inputs, request, repeat) -> Sweep:
    from ..inputs import quantize
    t = case.technique
    ref = REFERENCES[t.name](inputs, case.params)
    half_in = {k: quantize(a, "float16") for k, a in inputs.items()}
    half_ref = {k: quantize(a, "float16") for k, a in
                REFERENCES[t.name](half_in, case.params).items()}
    points = [Point(m, _error(half_ref if m == "medium" else ref, ref, t))
              for m in PRECISION_MODES]
    for n in emitting:
        v, base = request(n, case.params, False)
        reqs = [_precision_request(base, v, m) for m in PRECISION_MODES]
        for p, req, tm in zip(points, reqs, time_passes(runners[n], reqs, repeat)):
            p.time[n] = tm
            out = runners[n].run(req)
            if p.value == "medium":          # stored as float16 too
                out = {k: quantize(a, "float16") for k, a in out.items()}
            p.error[n] = _error(out, ref, t)
    return Sweep(PRECISION, "float64", "high", points,
                 "high is the default: the only mode validation gates against the "
                 "specifications (docs/precision.md); fast is measured, not bounded")
