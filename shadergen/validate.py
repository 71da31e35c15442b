"""Execute every variant of a pack on its backend and diff against the float64 reference.

For each (material, technique use): one set of seeded inputs, one reference, each target's
output compared with the reference, and the targets compared with each other. The pass/fail
rule is metrics.compare's; the tolerance is the technique's ([tolerance] in its
technique.toml, the one place it is declared).
"""
from __future__ import annotations

import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field, replace

import numpy as np

from .errors import fail
from .inputs import make_inputs
from .metrics import Metrics, compare, compare_pair
from .pack import Pack, PackEntry
from .plan import Variant, uniform_name
from . import precision_modes
from .received import as_float32
from .reference import REFERENCES
from .runners import BackendUnavailable, RunRequest, get_runner
from .runners.base import EXACT_FILTERING, CompileError
from .runners.isolated import IsolationFailure, isolated_runner, start_workers
from .target import targets as all_targets


@dataclass
class BackendResult:
    target: str
    status: str                       # ok | fail | error | skipped
    reason: str = ""
    device: str = ""
    metrics: dict[str, Metrics] = field(default_factory=dict)
    outputs: dict[str, np.ndarray] = field(default_factory=dict, repr=False)
    seconds: float = 0.0              # compile (first time) + upload + run + read back
    file: str = ""                    # the pack file it ran
    # Techniques with linearly filtered inputs (docs/validation.md, "Texture filtering"):
    # `metrics` and `outputs` are the exact form's (SG_EXACT_FILTERING); `hardware` is the
    # shipped hardware form against the reference, gated only where the device filters with
    # float weights (subtexel_bits None), else measured and reported.
    hardware: dict[str, Metrics] = field(default_factory=dict)
    subtexel_bits: int | None = None
    log: str = ""                     # the compiler's whole log, when it rejected the source

    @property
    def hardware_gated(self) -> bool:
        return bool(self.hardware) and self.subtexel_bits is None

    @property
    def filter_label(self) -> str:
        """How the hardware filter was judged: '' (float weights, gated), '8-bit', or
        'quantized' where the probe found no grid (runners.base.subtexel_bits)."""
        if self.subtexel_bits is None:
            return ""
        return f"{self.subtexel_bits}-bit" if self.subtexel_bits else "quantized"

    def to_json(self, timings: bool = True) -> dict:
        d = {"target": self.target, "status": self.status, "reason": self.reason,
             "device": self.device, "file": self.file,
             "metrics": {k: m.to_json() for k, m in self.metrics.items()}}
        if self.hardware:
            d["hardware_filter"] = {"subtexel_bits": self.subtexel_bits,
                                    "gated": self.hardware_gated,
                                    "metrics": {k: m.to_json()
                                                for k, m in self.hardware.items()}}
        if self.log:
            d["log"] = self.log
        if timings:
            d["seconds"] = round(self.seconds, 4)
        return d


@dataclass
class CaseResult:
    material: str
    slot: str
    technique: str
    backends: list[BackendResult]
    cross: dict[str, Metrics] = field(default_factory=dict)   # "glsl~opencl:output" -> metrics
    reference: dict[str, np.ndarray] = field(default_factory=dict, repr=False)
    inputs: dict[str, np.ndarray] = field(default_factory=dict, repr=False)
    error: str = ""                   # the case could not be validated at all (no reference)
    category: str = ""
    tolerance_reason: str = ""
    channels: dict[str, int] = field(default_factory=dict)    # output -> channels compared
    params: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return not self.error and all(b.status in ("ok", "skipped") for b in self.backends) \
            and all(m.ok for m in self.cross.values())

    def to_json(self, timings: bool = True) -> dict:
        return {"material": self.material, "slot": self.slot, "technique": self.technique,
                "category": self.category, "ok": self.ok, "error": self.error,
                "params": self.params, "tolerance_reason": self.tolerance_reason,
                "backends": [b.to_json(timings) for b in self.backends],
                "cross": {k: m.to_json() for k, m in self.cross.items()}}


@dataclass
class Report:
    scene: str
    size: tuple[int, int]
    cases: list[CaseResult]
    seed: int = 0
    seconds: float = 0.0

    @property
    def ran(self) -> int:
        return sum(b.status not in ("skipped",) for c in self.cases for b in c.backends)

    @property
    def skipped(self) -> dict[str, str]:
        return {b.target: b.reason for c in self.cases for b in c.backends if b.status == "skipped"}

    @property
    def devices(self) -> dict[str, str]:
        return {b.target: b.device for c in self.cases for b in c.backends if b.device}

    @property
    def ok(self) -> bool:
        return all(c.ok for c in self.cases)

    @property
    def failures(self) -> list[str]:
        """One line per failed check: 'material.slot technique backend[:output]: why'."""
        out = []
        for c in self.cases:
            where = f"{c.material}.{c.slot} {c.technique}"
            if c.error:
                out.append(f"{where}: {c.error}")
            for b in c.backends:
                if b.status == "error":
                    why = "\n    ".join(b.reason.splitlines()[:6]) if b.reason else "error"
                    out.append(f"{where} {b.target}: {why}")
                for o, m in b.metrics.items():
                    if not m.ok:
                        out.append(f"{where} {b.target}:{o}: {_why(m)}")
                for o, m in b.hardware.items():
                    if b.hardware_gated and not m.ok:
                        out.append(f"{where} {b.target}:{o} (hardware filter): {_why(m)}")
            for k, m in c.cross.items():
                if not m.ok:
                    out.append(f"{where} {k}: {_why(m)}")
        return out

    def to_json(self, timings: bool = True) -> dict:
        """timings=False leaves out the seconds, so equal runs give byte-equal JSON."""
        d = {"scene": self.scene, "size": list(self.size), "seed": self.seed,
             "ok": self.ok, "ran": self.ran, "skipped": self.skipped,
             "devices": self.devices, "failures": self.failures,
             "cases": [c.to_json(timings) for c in self.cases]}
        if timings:
            d["seconds"] = round(self.seconds, 3)
        return d


def _why(m: Metrics) -> str:
    if m.nonfinite:
        return f"{m.nan} NaN, {m.inf} Inf"
    return f"max_abs {m.max_abs:.3g} > {m.tolerance:.3g} on {m.over:.1%} of pixels"


def coarsest(bits) -> int | None:
    """The least precise of several filter precisions (None: float weights; 0: quantized,
    grid unknown, the coarsest of all)."""
    known = [b for b in bits if b is not None]
    return min(known) if known else None


def param_values(v: Variant) -> dict:
    """The variant's parameter values as its shader receives them (float32: received.py)."""
    return as_float32(v.technique, {k: p.value for k, p in v.params.items()})


def request_for(v: Variant, source: str, inputs: dict, size: tuple[int, int],
                binary: bytes | None = None) -> RunRequest:
    # textures in declared order, whatever order `inputs` has (a manifest's sorted keys):
    # runners bind them by position, as the sources declare them (layout(binding), argument)
    return RunRequest(
        source=source, entry=v.entry, size=size, binary=binary,
        textures={n: inputs[n] for n in v.technique.inputs if n in inputs},
        filters={n: i.filter for n, i in v.technique.inputs.items()},
        formats={n: i.format for n, i in v.technique.inputs.items()},
        uniforms={uniform_name(p.name): (p.type, p.value) for p in v.uniforms},
        outputs=list(v.technique.outputs),
        options=precision_modes.build_options(v.target, v.precision),
        stage=request_stage(v))


def request_stage(v: Variant) -> str:
    """The stage a run of v asks for: a compute pass and a vertex program as such; otherwise
    "" (the runner tells from the source, so a pack file is run as what it is)."""
    return v.stage if v.stage in ("comp", "vert") else ""


def run_entry(e: PackEntry, inputs: dict, size: tuple[int, int],
              device: str | None = None) -> dict[str, np.ndarray]:
    """Execute one pack entry; raises BackendUnavailable / CompileError."""
    return get_runner(e.variant.target.runner, device).run(
        request_for(e.variant, e.source, inputs, size, e.binary))


def _stale(e: PackEntry) -> str:
    """Why a compiled module read from a pack is not what its source compiles to ("" when it
    is, or when it came from no pack): a host runs the module, so a source edited after the
    build must not pass validation through a module that no longer matches it (checked where
    the compiler is installed). Raises CompileError where the source does not compile."""
    if e.shipped_binary is None:
        return ""
    try:
        if e.compiled() == e.shipped_binary:
            return ""
    except BackendUnavailable:   # no compiler here: the module runs as shipped, unchecked
        return ""
    from .binaries import file_for
    return (f"{file_for(e.variant)} is not the compile of {e.variant.file} (edited after "
            f"the build?): rebuild the pack")


def _tolerance(declared: float, budget: float | None) -> float:
    """The bound a result must meet: the technique's tolerance, tightened to the scene's
    error budget where the scene sets one (`error_budget = ...`, docs/dsl.md)."""
    return declared if budget is None else min(declared, budget)


def _run_backend(e: PackEntry, inputs, size, ref, device: str | None,
                 budget: float | None = None, timeout: float | None = None) -> BackendResult:
    """One entry on its backend: in this process (timeout None) or in its backend's worker
    process with that per-run time limit (runners.isolated)."""
    v = e.variant
    try:
        runner = get_runner(v.target.runner, device) if timeout is None else \
            isolated_runner(v.target.runner, device, timeout)
    except BackendUnavailable as err:
        return BackendResult(v.target.name, "skipped", str(err), file=v.file)
    t0 = time.perf_counter()
    linear = v.technique.filters_linearly
    try:
        req = request_for(v, e.source, inputs, size, e.binary)
        stale = _stale(e)
        if stale:
            return BackendResult(v.target.name, "error", stale, runner.describe(), file=v.file)
        hardware = _stored(v, runner.run(req))
        exact = _stored(v, runner.run(replace(req, defines=[EXACT_FILTERING]))) if linear \
            else hardware
        bits = coarsest(runner.subtexel_bits(i.format) for i in v.technique.inputs.values()
                        if i.filter == "linear") if linear else None
    except BackendUnavailable as err:   # the tool compiling what it ships is missing
        return BackendResult(v.target.name, "skipped", str(err), file=v.file)
    except CompileError as err:
        return BackendResult(v.target.name, "error",
                             "compile failed:\n" + "\n".join(err.head()), runner.describe(),
                             seconds=time.perf_counter() - t0, file=v.file, log=str(err))
    except IsolationFailure as err:   # stopped at its time limit, or its process died
        return BackendResult(v.target.name, "error", f"run failed: {err}", runner.describe(),
                             seconds=time.perf_counter() - t0, file=v.file)
    except Exception as err:   # a driver/runtime failure of this backend, not of the others
        return BackendResult(v.target.name, "error",
                             f"run failed: {type(err).__name__}: {err}", runner.describe(),
                             seconds=time.perf_counter() - t0, file=v.file)
    seconds = time.perf_counter() - t0
    tol = precision_modes.tolerance(_tolerance(v.technique.tolerance.max_abs, budget),
                                    v.precision)
    relative = precision_modes.judged_relative(v.technique.tolerance.relative, v.precision)

    gated = precision_modes.gated(v.precision, v.target)

    def against_reference(out):
        return {o.name: replace(compare(out[o.name], ref[o.name], tol, o.channels, relative),
                                gated=gated)
                for o in v.technique.outputs.values()}

    r = BackendResult(v.target.name, "ok", "", runner.describe(), against_reference(exact),
                      exact, seconds, v.file)
    if linear:
        r.hardware, r.subtexel_bits = against_reference(hardware), bits
    gated = list(r.metrics.values()) + (list(r.hardware.values()) if r.hardware_gated else [])
    r.status = "ok" if all(m.ok for m in gated) else "fail"
    return r


def _stored(v: Variant, outputs: dict) -> dict:
    """The outputs as the host stores them in the variant's precision mode (medium: float16)."""
    return {n: precision_modes.store(a, v.technique.outputs[n].format, v.precision)
            if n in v.technique.outputs else a for n, a in outputs.items()}


def _groups(pack: Pack, targets: list[str] | None) -> dict[tuple[str, str], list[PackEntry]]:
    groups: dict[tuple[str, str], list[PackEntry]] = {}
    for e in pack.entries:
        if targets is None or e.variant.target.name in targets:
            groups.setdefault((e.variant.material, e.variant.slot), []).append(e)
    return groups


def count_cases(pack: Pack, targets: list[str] | None = None) -> int:
    """How many cases validate_pack will report (for a progress bar)."""
    return len(_groups(pack, targets))


def validate_case(entries: list[PackEntry], size: tuple[int, int], seed: int = 0,
                  devices: dict[str, str] | None = None,
                  budget: float | None = None, timeout: float | None = None) -> CaseResult:
    """One material slot: every entry (one per target) on the same inputs; `budget` is the
    scene's error budget (None: the technique's tolerances alone); `timeout`: run each
    backend isolated with that per-run limit (validate_pack's `isolate`)."""
    v = entries[0].variant
    t = v.technique
    case = CaseResult(v.material, v.slot, t.name, [], category=t.category,
                      tolerance_reason=t.tolerance.reason.strip(),
                      channels={o.name: o.channels for o in t.outputs.values()},
                      params=param_values(v))
    if t.name not in REFERENCES:
        case.error = f"no float64 reference registered for technique {t.name!r}"
        return case
    case.inputs = {n: precision_modes.store(a, t.inputs[n].format, v.precision)
                   for n, a in make_inputs(t.inputs, size, seed).items()}   # as stored
    try:
        case.reference = REFERENCES[t.name](case.inputs, param_values(v))
    except Exception as err:   # a reference bug must not hide the other cases' results
        case.error = f"reference of {t.name} raised {type(err).__name__}: {err}"
        return case
    want = (size[1], size[0])
    for o in t.outputs.values():
        got = np.shape(case.reference.get(o.name))
        if got[:2] != want or len(got) != 3 or got[2] < o.channels:
            case.error = (f"reference of {t.name} gives output {o.name!r} shape {got}, "
                          f"expected {want + (4,)}")
            return case
        bad = int(np.count_nonzero(~np.isfinite(case.reference[o.name][..., :o.channels])))
        if bad:   # a backend cannot be checked where the mathematics gives no number
            case.error = (f"reference of {t.name} is NaN/Inf in {bad} value(s) of output "
                          f"{o.name!r} at {size[0]}x{size[1]}")
            return case
    case.backends = [_run_backend(e, case.inputs, size, case.reference,
                                  (devices or {}).get(e.variant.target.name), budget, timeout)
                     for e in entries]
    ran = [b for b in case.backends if b.outputs]
    for i, a in enumerate(ran):
        for b in ran[i + 1:]:
            for o in t.outputs.values():
                m = compare_pair(
                    a.outputs[o.name], b.outputs[o.name],
                    precision_modes.cross_tolerance(_tolerance(t.tolerance.cross, budget),
                                                    v.precision),
                    o.channels, precision_modes.judged_relative(t.tolerance.relative,
                                                                v.precision))
                m.gated = all(precision_modes.gated(v.precision, all_targets()[n])
                              for n in (a.target, b.target))
                case.cross[f"{a.target}~{b.target}:{o.name}"] = m
    return case


def _case_job(job) -> CaseResult:
    """validate_case in a worker process; without `keep` the images stay there (only the
    figures come back: at 1024x1024 a case's arrays are ~100 MB to pickle)."""
    *args, keep = job
    case = validate_case(*args)
    if not keep:
        case.inputs, case.reference = {}, {}
        for b in case.backends:
            b.outputs = {}
    return case


def default_jobs(size: tuple[int, int], cases: int) -> int:
    """Worker processes worth starting: one per core at 256x256 and above (inputs and the
    float64 reference are CPU work that grows with the pixels), none below (a worker's start,
    ~1 s, costs more than it saves)."""
    if cases < 2 or size[0] * size[1] < 256 * 256:
        return 1
    return min(cases, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
               else os.cpu_count() or 1)


def validate_pack(pack: Pack, size: tuple[int, int] | None = None,
                  targets: list[str] | None = None, seed: int = 0,
                  progress=None, devices: dict[str, str] | None = None,
                  jobs: int = 1, keep_images: bool = True,
                  isolate: float | None = None) -> Report:
    """Validate every case of `pack` at `size` (default: the pack's resolution) on `targets`
    (default: all it has); `devices` maps a target name to a device spec (runners.base);
    `progress(case)` is called after each case. `jobs` worker processes validate cases side
    by side (default 1: in this process; the CLI's --jobs 0 takes default_jobs). Workers are
    spawned: a script calling this with jobs > 1 needs the `if __name__ == "__main__":`
    guard, and what it patched in its own process is not in theirs; each opens its own
    contexts on the same devices. With `keep_images` False, workers return figures without
    the arrays (no report images). `isolate` (seconds; the CLI's --run-timeout) runs each
    backend in one worker process of its own with that per-run time limit, so a source that
    hangs or crashes its driver is that run's error (runners.isolated); None: in process."""
    t0 = time.perf_counter()
    size = tuple(size or pack.resolution)
    for e in pack.entries:
        need = e.variant.technique.min_size
        if size[0] < need[0] or size[1] < need[1]:
            raise fail(f"{e.variant.technique.name} (material '{e.variant.material}') needs "
                       f"images of at least {need[0]}x{need[1]}; asked {size[0]}x{size[1]}",
                       e.variant.span, hint=f"use --size {max(size[0], need[0])}x"
                       f"{max(size[1], need[1])} or larger", code="E-size")
    groups = list(_groups(pack, targets).values())
    jobs = max(1, jobs)
    cases = []
    if jobs == 1:
        if isolate is not None:       # every backend's worker starts at once
            start_workers(sorted({(e.variant.target.runner,
                                   (devices or {}).get(e.variant.target.name))
                                  for g in groups for e in g}, key=str), isolate)
        results = (validate_case(entries, size, seed, devices, pack.error_budget, isolate)
                   for entries in groups)
        for case in results:
            cases.append(case)
            if progress:
                progress(case)
        return Report(pack.scene, size, cases, seed, time.perf_counter() - t0)
    # spawn, not fork: the parent may hold GL/CL contexts, which a forked child must not use
    # (and the -I technique roots, which a spawned worker must add again)
    from .resources import add_technique_roots, extra_technique_roots
    with ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("spawn"),
                             initializer=add_technique_roots,
                             initargs=(extra_technique_roots(),)) as pool:
        work = [(entries, size, seed, devices, pack.error_budget, isolate, keep_images)
                for entries in groups]
        for case in pool.map(_case_job, work):
            cases.append(case)
            if progress:
                progress(case)
    return Report(pack.scene, size, cases, seed, time.perf_counter() - t0)
