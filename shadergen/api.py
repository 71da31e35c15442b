"""The public Python API: what the CLI uses, usable from a user's own tests (docs/validation.md).

    from shadergen import api
    inputs = api.default_inputs("skin_oily_blinn_phong", size=(64, 64))
    out = api.run_technique("skin_oily_blinn_phong", inputs, {"f0": 0.04}, backend="opencl")
    ref = api.run_reference("skin_oily_blinn_phong", inputs, {"f0": 0.04})
    m = api.compare(out["specular"], ref["specular"], 1e-5)      # Metrics: .ok, .max_abs, ...
    case = api.validate_technique("skin_oily_blinn_phong")      # every backend, like the CLI
    pack = api.build("examples/skin.sg", out_dir="out")         # out/skin, like `shadergen build`
    info = api.inspect(pack)                                    # like `shadergen inspect --json`

Inputs are name -> (H, W, C) arrays, C in 1..4 (missing channels are filled with 0, alpha with
1); both the backends and the reference get them as float32 quantized to the format the
technique declares (8-bit, half), exactly as validation does.
"""
from __future__ import annotations

import functools
import importlib
import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from .catalog import Technique, techniques
from .errors import ShadergenError, fail  # noqa: F401  (re-exported)
from .ir import ParamValue
from .pack import Pack, PackEntry, build_pack
from .plan import Plan, Variant, make_plan
from .target import targets

if TYPE_CHECKING:         # annotations only: these load on first use (see _LAZY)
    import numpy as np

    from .metrics import Metrics, compare  # noqa: F401
    from .runners import BackendUnavailable, CompileError  # noqa: F401
    from .validate import CaseResult, Report

# Names this module re-exports from the execution side (numpy, the runners, validation):
# imported when first asked for, so `build` never pays for them (docs/performance.md).
_LAZY = {"Metrics": "metrics", "compare": "metrics", "BackendUnavailable": "runners",
         "CompileError": "runners", "can_start": "runners", "CaseResult": "validate",
         "Report": "validate", "run_entry": "validate", "validate_case": "validate",
         "validate_pack": "validate", "REFERENCES": "reference", "input_size": "inputs",
         "make_inputs": "inputs", "quantize": "inputs", "render_variant": "render",
         "check_file": "dsl"}


def __getattr__(name: str):
    if name in _LAZY:
        return getattr(importlib.import_module(f".{_LAZY[name]}", __package__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _lazy(*names):
    return [__getattr__(n) for n in names]

DEFAULT_SIZE = (64, 64)


def _technique(name: str) -> Technique:
    t = techniques().get(name)
    if t is None:
        raise fail(f"unknown technique {name!r}", hint="see `shadergen list`")
    return t


def _variant(technique: str, target: str, params: dict | None) -> Variant:
    t = _technique(technique)
    if target not in targets():
        raise fail(f"unknown backend {target!r}", hint="targets: " + ", ".join(targets()))
    if not targets()[target].emits(technique):
        raise fail(f"target {target} has no form of {technique}",
                   hint="targets emitting it: " + ", ".join(
                       n for n, tg in targets().items() if tg.emits(technique)))
    params = dict(params or {})
    unknown = set(params) - set(t.params)
    if unknown:
        raise fail(f"{technique} has no parameter(s) {sorted(unknown)}",
                   hint="parameters: " + ", ".join(t.params))
    missing = [n for n, p in t.params.items() if p.default is None and n not in params]
    if missing:
        raise fail(f"{technique} needs parameter(s) {missing}: they have no default")
    for n, value in params.items():
        why = t.params[n].problem(value)
        if why:
            raise fail(f"{technique}: parameter {why}", code="E-type")
    values = {n: p.default for n, p in t.params.items()} | params
    for n, value in values.items():
        why = t.params[n].count_problem(value, values)
        if why:
            raise fail(f"{technique}: parameter {why}", code="E-length")
    # Every parameter that may be a uniform is one, so the same source serves any value.
    pv = {n: ParamValue(n, p.type, params.get(n, p.default), p.uniform)
          for n, p in t.params.items()}
    return Variant("api", t.slot, t, targets()[target], pv)


def default_inputs(technique: str, size=DEFAULT_SIZE, seed: int = 0) -> dict[str, np.ndarray]:
    """The procedural inputs validation uses for this technique at `size` (width, height);
    the caller's own copies (validation shares read-only ones)."""
    make_inputs, = _lazy('make_inputs')
    return {n: a.copy() for n, a in make_inputs(_technique(technique).inputs, tuple(size),
                                                   seed).items()}


def prepare_inputs(technique: str, inputs: dict[str, np.ndarray],
                   size: tuple[int, int] | None = None) -> tuple[dict[str, np.ndarray], tuple]:
    """User arrays -> what every backend and the reference read: RGBA float32, quantized to
    each input's declared format; returns (inputs, output size). The size is `size`, else
    what the arrays imply through each input's declared scale."""
    import numpy as np
    input_size, quantize = _lazy('input_size', 'quantize')
    t = _technique(technique)
    missing, extra = set(t.inputs) - set(inputs), set(inputs) - set(t.inputs)
    if missing or extra:
        raise fail(f"{technique} inputs: missing {sorted(missing)}, unknown {sorted(extra)}",
                   hint="inputs: " + ", ".join(t.inputs))
    out = {}
    for name, spec in t.inputs.items():
        a = np.asarray(inputs[name], np.float64)
        if a.ndim == 2:
            a = a[..., None]
        if a.ndim != 3 or not 1 <= a.shape[2] <= 4:
            raise fail(f"input {name!r}: shape {a.shape}, expected (H, W) or (H, W, 1..4)")
        if a.shape[2] < 4:
            fill = np.zeros(a.shape[:2] + (4 - a.shape[2],))
            fill[..., -1] = 1.0                          # missing alpha reads 1, as in GL
            a = np.concatenate([a, fill], -1)
        out[name] = quantize(a, spec.format)
    if size is None:
        first = next(iter(t.inputs.values()), None)
        size = (DEFAULT_SIZE if first is None else
                tuple(max(1, round(d / first.scale)) for d in out[first.name].shape[1::-1]))
    for name, spec in t.inputs.items():
        want = input_size(spec, size)
        if out[name].shape[1::-1] != want:
            raise fail(f"input {name!r} is {out[name].shape[1]}x{out[name].shape[0]}, expected "
                       f"{want[0]}x{want[1]} for a {size[0]}x{size[1]} output (scale "
                       f"{spec.scale:g})")
    return out, tuple(size)


def run_technique(technique: str, inputs: dict[str, np.ndarray] | None = None,
                  params: dict | None = None, backend: str | None = None,
                  size: tuple[int, int] | None = None, seed: int = 0,
                  device: str | None = None) -> dict[str, np.ndarray]:
    """Generate `technique` for `backend` (a target name; default: the first target, by name,
    whose runner can start here), run it on `inputs` (default: the validation inputs at
    `size`) on `device` (runners.base; default: environment) and return output name ->
    (H, W, 4) float32, row 0 = pixel y 0. Raises BackendUnavailable when the backend cannot
    start, CompileError when it rejects the source."""
    can_start, BackendUnavailable, render_variant, run_entry = _lazy('can_start', 'BackendUnavailable', 'render_variant', 'run_entry')
    if backend is None:
        backend = next((n for n, t in sorted(targets().items())
                        if t.emits(technique) and can_start(t.runner)), None)
        if backend is None:
            raise BackendUnavailable("no target's runner can start here")
    v = _variant(technique, backend, params)
    if inputs is None:
        size = tuple(size or DEFAULT_SIZE)
        inputs = default_inputs(technique, size, seed)
    else:
        inputs, size = prepare_inputs(technique, inputs, size)
    return run_entry(PackEntry(v, render_variant(v)), inputs, size, device)


def run_reference(technique: str, inputs: dict[str, np.ndarray], params: dict | None = None,
                  size: tuple[int, int] | None = None) -> dict[str, np.ndarray]:
    """The independent float64 reference of `technique` on the same (prepared) inputs."""
    REFERENCES, = _lazy('REFERENCES')
    t = _technique(technique)
    unknown = set(params or {}) - set(t.params)
    if unknown:
        raise fail(f"{technique} has no parameter(s) {sorted(unknown)}")
    if technique not in REFERENCES:
        raise fail(f"no float64 reference registered for {technique!r}")
    inputs, _ = prepare_inputs(technique, inputs, size)
    values = {n: p.default for n, p in t.params.items()} | dict(params or {})
    return REFERENCES[technique](inputs, values)


def validate_technique(technique: str, params: dict | None = None,
                       backends: list[str] | None = None, size=DEFAULT_SIZE, seed: int = 0,
                       devices: dict[str, str] | None = None) -> CaseResult:
    """Validate one technique as `shadergen validate` does (procedural inputs, every backend
    vs the reference and vs each other); `.ok`, `.backends[i].metrics`, `.cross`."""
    render_variant, validate_case = _lazy('render_variant', 'validate_case')
    names = backends or [n for n, t in targets().items() if t.runner and t.emits(technique)]
    entries = []
    for b in names:
        v = _variant(technique, b, params)
        entries.append(PackEntry(v, render_variant(v)))
    return validate_case(entries, tuple(size), seed, devices)


def validate_file(path: str | Path, scene: str | None = None, backends: list[str] | None = None,
                  size: tuple[int, int] | None = None, seed: int = 0,
                  devices: dict[str, str] | None = None, *, defines=(), materials=(),
                  techniques=(), include=(), frame: bool = False):
    """Check, plan, generate and validate a .sg file's scene, as `shadergen validate` does
    (`defines` as -D, `materials` / `techniques` as --material / --technique, `include` as
    -I); returns the Report, or with `frame` the FrameReport of `validate --frame`."""
    from .overrides import apply_defines
    from .plan import select
    from .resources import add_technique_roots
    add_technique_roots(include)
    check_file, validate_pack = _lazy('check_file', 'validate_pack')
    prog = check_file(path)
    pack = build_pack(make_plan(apply_defines(prog.scene(scene), defines)))
    if frame:
        from .frame_validate import validate_frame
        return validate_frame(pack, size, backends, seed, devices)
    pack.entries = select(pack.entries, materials, techniques)
    return validate_pack(pack, size, backends, seed, devices=devices)


@dataclass
class Built:
    """What a build produced: the pack folder, the plan it came from, the checked program
    (its warnings), and the files the pack depends on (the depfile's list)."""
    folder: Path
    plan: Plan | None         # None: a no-op rebuild that read nothing (buildcache)
    program: object
    source: str
    recorded: dict | None = None     # the build record (buildcache), when there is one

    @property
    def summary(self) -> dict:
        """Variants, techniques and targets written (what `build` prints)."""
        if self.plan is None:           # a no-op rebuild: what its record says
            return self.recorded["summary"]
        return {"variants": len(self.plan.variants), "techniques": self.plan.techniques,
                "targets": self.plan.targets}

    @functools.cached_property
    def deps(self) -> list[str]:
        return build_deps(self.source, self.plan, self.program)


def build_deps(source: str, plan: Plan, prog) -> list[str]:
    """Every file a build read: the scene, its imports, the templates and declarations, and
    the cost table `auto` knobs were resolved from."""
    from .render import template_files
    return sorted(set(prog.sources) | {source} |
                  {str(p) for v in plan.variants for p in template_files(v)} |
                  ({str(plan.cost_table)} if plan.cost_table else set()))


def build_scene(source: str | Path, out_dir: str | Path = "out", *, output=None,
                scene: str | None = None, targets=None, materials=(), techniques_=(),
                depfile: str | Path | None = None, allow_outside_imports: bool = False,
                on_plan=None, defines=(), include=(), reuse_unchanged: bool = False,
                jobs: int = 1) -> Built:
    """`shadergen build` (the CLI calls this): check, plan, select, write the pack atomically
    into `output` (else `out_dir`/<scene>/), then the depfile. Every refusal (an unknown
    target or selection, a depfile that names an input or cannot spell a path, a folder that
    is not a pack) comes before anything is written. `on_plan(plan, program)` runs before
    writing. `defines`: "KEY=VALUE" strings, as `-D` (shadergen.overrides). `include`:
    folders of user techniques, as `-I` (resources.add_technique_roots; trusted code).
    `reuse_unchanged`: return at once, reading nothing, when this very request was built
    before and nothing it read or wrote has changed (buildcache.unchanged_build; the CLI
    asks unless --plan, as on_plan is then not called). Never with -I. `jobs`: processes
    rendering (incremental.render_all; the same bytes)."""
    from . import buildcache
    started = buildcache.now_ns()
    request = None
    if reuse_unchanged and not include:
        request = {"source": str(source), "cwd": os.getcwd(), "out_dir": str(out_dir),
                   "output": None if output is None else str(output), "scene": scene,
                   "targets": None if targets is None else list(targets),
                   "materials": list(materials), "techniques": list(techniques_),
                   "depfile": None if depfile is None else str(depfile),
                   "allow_outside_imports": allow_outside_imports, "defines": list(defines)}
        request = buildcache.request_key(request)
        hit = buildcache.unchanged_build(request, None if depfile is None else Path(depfile))
        if hit is not None:
            return Built(Path(hit["folder"]), None, None, str(source), hit)
    from .resources import add_technique_roots
    add_technique_roots(include)
    from .overrides import apply_defines
    from .pack import check_depfile_path, escape_make, inside, write_depfile
    from .plan import select
    from .target import checked_targets
    targets = checked_targets(targets)
    source = str(source)
    from .dsl import check_file
    prog = check_file(source, allow_outside_imports=allow_outside_imports)
    sc = apply_defines(prog.scene(scene), defines)
    plan = make_plan(sc, targets)
    plan.variants = select(plan.variants, materials, techniques_)
    if plan.frame is not None and (materials or techniques_):
        plan.frame = None          # a part of a frame is no frame a host could run
        plan.notes.append(f"scene {sc.name}'s frame is not in the pack: --material / "
                          f"--technique select part of it")
    if on_plan:
        on_plan(plan, prog)
    dest = Path(output) if output else Path(out_dir) / sc.name
    if depfile is not None:
        deps = build_deps(source, plan, prog)
        check_depfile_path(Path(depfile), deps)
        for d in deps + [str(dest / "manifest.json")]:
            escape_make(d)
    from .incremental import write_plan
    written = write_plan(plan, dest, None if depfile is None else Path(depfile), jobs)
    dest, text = written.folder, None
    if depfile is not None:
        text = write_depfile(Path(depfile), str(dest / "manifest.json"), deps)
    built = Built(dest, plan, prog, source)
    if request is not None:
        in_pack = inside(None if depfile is None else Path(depfile), dest)
        buildcache.record_build(request, started, list(prog.sources) + [source], dest,
                                built.summary, not prog.warnings and not plan.notes,
                                None if depfile is None else Path(depfile),
                                next(iter(in_pack), None), text)
        built.recorded = {"request": request}
    return built


def build(source: str | Path, out_dir: str | Path = "out", scene: str | None = None,
          targets: list[str] | None = None, depfile: str | Path | None = None, *,
          output: str | Path | None = None, materials=(), techniques=(), defines=(),
          include=()) -> Path:
    """Build a .sg file's scene as `shadergen build` does (the same checks and options:
    `output` is the pack folder itself, else `out_dir`/<scene>/; `targets`, `materials`,
    `techniques` select; `defines` override parameters as `-D`; a depfile when asked for);
    returns the pack folder."""
    return build_scene(source, out_dir, output=output, scene=scene, targets=targets,
                       materials=materials, techniques_=techniques, depfile=depfile,
                       defines=defines, include=include, reuse_unchanged=True).folder


def inspect(pack: str | Path) -> dict:
    """What a built pack holds, as `shadergen inspect PACK --json` prints it (programs,
    bindings, sizes, sha256 of the files, the pass graph; keys: docs/validation.md)."""
    from .inspect_pack import inspect_pack
    return inspect_pack(pack)


def validate_pack_dir(folder: str | Path, backends: list[str] | None = None,
                      size: tuple[int, int] | None = None, seed: int = 0,
                      devices: dict[str, str] | None = None) -> Report:
    """Validate a pack on disk (as `shadergen validate out/<scene>`)."""
    from .pack import load_pack
    validate_pack, = _lazy("validate_pack")
    return validate_pack(load_pack(Path(folder)), size, backends, seed, devices=devices)


def write_report(report: Report, folder: str | Path, bench_plots=None) -> Path:
    """report.html + a PNG a case + report.json into `folder`; returns the HTML's path.
    `bench_plots`: a folder of `shadergen bench --plot` PNGs the summary links to."""
    from .report import write_report as write
    return write(report, folder, bench_plots)


__all__ = ["BackendUnavailable", "CaseResult", "CompileError", "Metrics", "Pack", "Report",
           "ShadergenError", "build", "compare", "default_inputs", "inspect", "prepare_inputs",
           "run_reference", "run_technique", "validate_file", "validate_pack_dir",
           "validate_technique", "write_report"]
