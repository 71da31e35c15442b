"""Run a technique's stress cases on every backend and judge them.

Per parameter set: one input image holding every planted case (cases.py), the float64
reference, then each backend's program (built once with every parameter that may be a
uniform as one, so the drawn sets reuse it) on those inputs. A value fails when it is
NaN/Inf where the reference is finite, outside the output's declared range, or further than
the technique's tolerance from the reference (or from another backend). The tolerance is
declared for outputs of magnitude <= 1 (each technique.toml's reason); float error is
relative, so the stress scales it by max(1, |reference|): drawn light colours of 64 make
outputs of 64, whose float32 step alone is 8e-6.

Where a technique declares its formula discontinuous or ill-conditioned on part of its domain
(`[stress] backward`, with the reason: Cook-Torrance's N.V > 0 step, Ward's 1/sqrt(N.L N.V)
at grazing), a value is judged by backward error: against the interval of the reference over
the inputs moved by +-backward ULP (float32), widened by the tolerance. A float32 evaluation
is only ever as good as the exact one at inputs a few ULP away; everywhere else the interval
is the reference itself.
"""
from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field, replace

import numpy as np

from ..catalog import Technique
from ..inputs import make_inputs, quantize
from ..plan import uniform_name
from .. import precision_modes
from ..precision_modes import MODES   # the scene's `precision` (docs/precision.md)
from ..reference import REFERENCES
from ..runners import BackendUnavailable, CompileError, get_runner
from ..runners.base import EXACT_FILTERING, RunRequest
from .cases import Plant, param_sets, plant_inputs, plants
from .domain import domain_of
from ..validate import request_stage

DEFAULT_SIZE = (32, 32)
BACKWARD_SAMPLES = 8          # reference evaluations spanning a backward-error interval


@dataclass
class Failure:
    technique: str
    where: str                   # material.slot, or the technique's name
    set_label: str
    params: dict
    check: str                   # backend, "a~b", or "reference"
    output: str
    why: str                     # "NaN", "Inf", "error", "range", "reference NaN", ...
    error: float                 # scaled error (inf: non-finite)
    pixel: tuple[int, int] | None = None
    channel: int = 0
    got: float | None = None
    want: float | None = None
    case: str = ""               # the planted case at the pixel ("" = generated input)
    texels: dict = field(default_factory=dict)   # input -> its texel at the pixel
    count: int = 0               # values failing this way in this set
    seed: int = 0

    def to_json(self) -> dict:
        def num(x):
            return None if x is None or not math.isfinite(x) else float(x)
        return {"technique": self.technique, "where": self.where, "set": self.set_label,
                "params": self.params, "check": self.check, "output": self.output,
                "why": self.why, "error": num(self.error), "count": self.count,
                "pixel": list(self.pixel) if self.pixel else None, "channel": self.channel,
                "got": num(self.got) if self.got is not None else None,
                "got_text": repr(self.got), "want": num(self.want), "case": self.case,
                "texels": self.texels, "seed": self.seed}


@dataclass
class TechniqueResult:
    technique: str
    where: str
    sets: int = 0
    cases: int = 0               # planted cases x sets (each also runs the generated image)
    values: int = 0              # output values checked, every backend
    nonfinite: dict = field(default_factory=dict)   # backend -> NaN/Inf count
    worst: dict = field(default_factory=dict)        # backend -> worst scaled error / tol
    failures: list[Failure] = field(default_factory=list)
    skipped: dict = field(default_factory=dict)      # backend -> why
    seconds: float = 0.0
    fast_findings: list[Failure] = field(default_factory=list)   # precision fast: reported
    mode: str = "high"

    @property
    def ok(self) -> bool:
        return not self.failures

    def to_json(self) -> dict:
        return {"technique": self.technique, "where": self.where, "ok": self.ok,
                "sets": self.sets, "cases": self.cases, "values": self.values,
                "nonfinite": self.nonfinite, "worst_over_tolerance": self.worst,
                "skipped": self.skipped, "precision": self.mode,
                "failures": [f.to_json() for f in self.failures],
                "fast_findings": [f.to_json() for f in self.fast_findings]}


def _case_at(cases: list[Plant], x: int, y: int) -> str:
    for c in cases:
        if c.block[0] <= x <= c.block[0] + 1 and c.block[1] <= y <= c.block[1] + 1:
            return c.label
    return ""


def _texels(t: Technique, inputs: dict, x: int, y: int) -> dict:
    out = {}
    for n, spec in t.inputs.items():
        a = inputs[n]
        yy, xx = min(int(y * spec.scale), a.shape[0] - 1), min(int(x * spec.scale), a.shape[1] - 1)
        out[n] = [float(v) for v in a[yy, xx]]
    return out


def _judge(t, where, label, params, check, output, got, want, tol, channels, cases, inputs,
           seed, lo_hi=None, pair=False, interval=None):
    """The worst failing value of `got` against `want` (or, given, against the `interval`
    (lo, hi) of the reference under backward perturbation) as one Failure (None if none)."""
    c = np.asarray(got, np.float64)[..., :channels]
    r = np.asarray(want, np.float64)[..., :channels]
    rf, cf = np.isfinite(r), np.isfinite(c)
    with np.errstate(invalid="ignore", over="ignore"):
        scale = np.maximum(1.0, np.abs(r))
        if pair:
            scale = np.maximum(scale, np.abs(c))
        dist = np.abs(c - r)
        if interval is not None:
            lo, hi = (np.asarray(a, np.float64)[..., :channels] for a in interval)
            # against the reference: the distance to the interval; two backends: their
            # difference less its width (both may sit anywhere inside it)
            dist = np.maximum(0.0, np.abs(c - r) - (hi - lo)) if pair else \
                np.maximum(0.0, np.maximum(lo - c, c - hi))
            dist = np.where(np.isfinite(dist), dist, np.abs(c - r))
        err = np.where(rf & cf, dist / np.where(rf & cf, scale, 1.0), 0.0)
    bad_nf = (rf & ~cf) | ((~rf & cf) if pair else False)
    bad = bad_nf | (err > tol)
    if lo_hi is not None and not pair:
        with np.errstate(invalid="ignore"):
            bad |= cf & ((c < lo_hi[0]) | (c > lo_hi[1]))
    n = int(np.count_nonzero(bad))
    if not n:
        return None, float(err.max(initial=0.0)) / tol
    score = np.where(bad_nf, np.inf, np.where(bad, err + 1.0, err))
    y, x, ch = np.unravel_index(int(np.argmax(score)), score.shape)
    g, w_ = float(c[y, x, ch]), float(r[y, x, ch])
    why = ("NaN" if math.isnan(g) else "Inf") if not math.isfinite(g) else \
        ("NaN/Inf in the other" if not math.isfinite(w_) else
         "out of range" if err[y, x, ch] <= tol else "error")
    return Failure(t.name, where, label, params, check, output, why,
                   math.inf if bad_nf[y, x, ch] else float(err[y, x, ch]), (int(x), int(y)),
                   int(ch), g, w_, _case_at(cases, x, y), _texels(t, inputs, x, y), n,
                   seed), math.inf if n and bad_nf.any() else float(err.max()) / tol


def stress_technique(t: Technique, variants: dict, base: dict, count: int = 8, seed: int = 0,
                     size: tuple[int, int] | None = None, where: str = "",
                     defines: tuple[str, ...] = (), edit=None,
                     mode: str = "high") -> TechniqueResult:
    """Stress `t` on `variants` (target name -> (Variant, source), every uniform-able
    parameter a uniform), around the parameter values `base`. `edit(source) -> source`, when
    given, changes every generated source before it runs (a test's planted bug).

    `mode` is the scene's precision: "high" gates everything; "medium" stores every input
    and output as float16 (what the shaders read and what is judged), arithmetic float32
    (no device here has float16 arithmetic: llvmpipe runs mediump as highp, this PoCL lacks
    cl_khr_fp16), judged with the tolerance plus binary16's 2^-11 of the stored output;
    "fast" turns the guards off (SG_FAST) and adds the target's fast_build_options: no
    specification bounds relaxed math, so its figures are measured and reported, and only
    a compile failure fails."""
    if mode not in MODES:
        raise ValueError(f"precision {mode!r}: one of {', '.join(MODES)}")
    defines = tuple(defines) + tuple(precision_modes.defines(mode))
    t0 = time.perf_counter()
    size = tuple(size or (max(DEFAULT_SIZE[0], t.min_size[0]), max(DEFAULT_SIZE[1], t.min_size[1])))
    where = where or t.name
    res = TechniqueResult(t.name, where, mode=mode)
    domain = domain_of(t)
    cases = plants(t, domain, size)
    generated = make_inputs(t.inputs, size, seed)
    runners = {}
    for name, (v, _) in variants.items():
        try:
            runners[name] = get_runner(v.target.runner)
        except BackendUnavailable as e:
            res.skipped[name] = str(e)
    for label, params in param_sets(t, base, domain, count, seed):
        res.sets += 1
        res.cases += len(cases)
        inputs = plant_inputs(t, domain, generated, params, cases)
        if mode == "medium":
            inputs = {k: quantize(v, "float16") if t.inputs[k].format == "float32" else v
                      for k, v in inputs.items()}
        args = (t, where, label, params)          # _judge's
        fargs = (t.name, where, label, params)    # a Failure's
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")   # a NaN the reference makes is judged below
                with np.errstate(all="ignore"):
                    ref = REFERENCES[t.name](inputs, params)
        except Exception as e:
            res.failures.append(Failure(*fargs, "reference", "", f"raised {type(e).__name__}: "
                                        f"{e}", math.inf, seed=seed))
            continue
        lo_hi_ref = _backward_interval(t, inputs, params, domain.backward, ref) \
            if domain.backward else None
        outs = {}
        for name, runner in runners.items():
            v, src = variants[name]
            entry = v.entry
            if label.startswith("edge") or label.startswith("declared") or label == "base":
                src, entry = _render_with(v, params)   # constants change: another program
            if edit:
                src = edit(src)
            req = RunRequest(src, entry, size, inputs,
                             filters={n: i.filter for n, i in t.inputs.items()},
                             uniforms={uniform_name(p.name): (p.type, params[p.name])
                                       for p in v.uniforms},
                             outputs=list(t.outputs),
                             options=precision_modes.build_options(v.target, mode),
                             stage=request_stage(v),
                             defines=list(defines) +
                             ([EXACT_FILTERING] if t.filters_linearly else []))
            try:
                outs[name] = runner.run(req)
                if mode == "medium":      # the outputs are stored as float16 too
                    outs[name] = {k: quantize(a, "float16") for k, a in outs[name].items()}
            except CompileError as e:
                res.failures.append(Failure(*fargs, name, "", "compile failed: " +
                                            " ".join(e.head(2)), math.inf, seed=seed))
        for o in t.outputs.values():
            r = ref[o.name]
            nf = int(np.count_nonzero(~np.isfinite(np.asarray(r)[..., :o.channels])))
            if nf:
                y, x = np.argwhere(~np.isfinite(np.asarray(r)[..., :o.channels]))[0][:2]
                res.failures.append(Failure(*fargs, "reference", o.name, "NaN/Inf in the "
                                            "reference", math.inf, (int(x), int(y)),
                                            case=_case_at(cases, x, y),
                                            texels=_texels(t, inputs, x, y), count=nf,
                                            seed=seed))
            tol = precision_modes.tolerance(t.tolerance.max_abs, mode)
            gated = {n: precision_modes.gated(mode, variants[n][0].target) for n in outs}
            for name, out in outs.items():
                res.values += out[o.name][..., :o.channels].size
                bad = int(np.count_nonzero(~np.isfinite(out[o.name][..., :o.channels])))
                res.nonfinite[name] = res.nonfinite.get(name, 0) + bad
                f, worst = _judge(*args, name, o.name, out[o.name], r, tol, o.channels,
                                  cases, inputs, seed, domain.ranges.get(o.name),
                                  interval=lo_hi_ref[o.name] if lo_hi_ref else None)
                res.worst[name] = max(res.worst.get(name, 0.0), worst)
                if f and gated[name]:
                    res.failures.append(f)
                elif f:
                    res.fast_findings.append(f)
            names = sorted(outs)
            for i, a in enumerate(names):
                for b in names[i + 1:]:
                    f, _ = _judge(*args, f"{a}~{b}", o.name, outs[a][o.name], outs[b][o.name],
                                  precision_modes.cross_tolerance(t.tolerance.cross, mode),
                                  o.channels, cases, inputs, seed,
                                  pair=True,
                                  interval=lo_hi_ref[o.name] if lo_hi_ref else None)
                    if f and gated[a] and gated[b]:
                        res.failures.append(f)
    res.seconds = time.perf_counter() - t0
    return res


def _backward_interval(t: Technique, inputs: dict, params: dict, ulp: int, base: dict) -> dict:
    """output -> (lo, hi): the reference's range over the inputs and float parameters scaled
    by 1 +- ulp 2^-24 (all up, all down, and two sign patterns drawn per component, fixed by
    a seed)."""
    rng = np.random.default_rng(ulp)
    eps = ulp * 2.0 ** -24
    refs = []
    for k in range(BACKWARD_SAMPLES):
        moved = {}
        for n, a in inputs.items():
            a = np.asarray(a, np.float64)
            sign = (1.0, -1.0)[k] if k < 2 else rng.choice((-1.0, 1.0), a.shape)
            moved[n] = a * (1.0 + sign * eps)
        # the parameters too: fl(cam - P) is the exact difference of operands moved by ULPs
        moved_params = dict(params)
        for n, p in t.params.items():
            if p.type in ("float", "vec2", "vec3", "vec4", "color"):
                v = np.asarray(params[n], np.float64)
                sign = (1.0, -1.0)[k] if k < 2 else rng.choice((-1.0, 1.0), v.shape)
                moved_params[n] = (v * (1.0 + sign * eps)).tolist()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            with np.errstate(all="ignore"):
                refs.append(REFERENCES[t.name](moved, moved_params))
    out = {}
    for o in t.outputs:
        stack = np.stack([np.asarray(r[o], np.float64) for r in refs] +
                         [np.asarray(base[o], np.float64)])
        out[o] = (np.nanmin(stack, 0), np.nanmax(stack, 0))
    return out


def _render_with(v, params: dict) -> tuple[str, str]:
    """v's source with its constants at `params` (uniforms keep their names), and its entry
    point (named by program: other constants, another name)."""
    from ..ir import ParamValue
    from ..render import render_variant
    pv = {n: ParamValue(n, p.type, params[n], p.uniform) for n, p in v.params.items()}
    w = replace(v, params=pv)
    return render_variant(w), w.entry
