"""Frame validation: the whole chained frame on each backend against the chained float64
reference, from identical external inputs (`shadergen validate SCENE --frame`).

Each pass runs on what the passes before it stored, as an engine would: every resource is
kept in its declared format (float16 levels, an RGBA8 RGBM buffer), so rounding that grows
along a chain is seen. The reference chain does the same in float64, storing each resource
in the same format. For every resource a pass writes the report gives:

- isolated: the pass run on the reference chain's stored inputs against the reference,
  gated by the technique's own tolerance (what per-pass validation checks);
- chained: the pass run on the backend's own chain, gated by the chain bound
  tol(pass) + gain(pass) * (the largest difference, measured, between what this backend's
  chain stored in the pass's inputs and what the reference chain stored there),
  gain being the technique's declared bound on how much its outputs move per unit change of
  its inputs ([tolerance] input_gain, default 1: filters, lerps and blends of their inputs).
  A value a pass gets within its tolerance can still store one format step apart (an RGBA8
  code, a half-float ULP): the measured input difference carries that down the chain.
  External inputs are identical: a pass reading only those is gated by its tolerance.

Linearly filtered passes run their exact-filtering form (SG_EXACT_FILTERING), the form
per-pass validation gates (docs/validation.md, "Texture filtering").
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from .catalog import Input, techniques
from .inputs import make_inputs, quantize
from .metrics import Metrics, compare
from .pack import Pack, PackEntry
from .reference import REFERENCES
from .runners import BackendUnavailable, get_runner
from .errors import fail
from .runners.base import EXACT_FILTERING
from .validate import _tolerance, param_values, request_for

def scaled(size: tuple[int, int], scale: float) -> tuple[int, int]:
    """A resource's (width, height) at `scale` of the frame's size (as inputs.input_size)."""
    return max(1, round(size[0] * scale)), max(1, round(size[1] * scale))


def sized(entry: dict, size: tuple[int, int]) -> tuple[int, int]:
    """A pass's or resource's (width, height): its fixed `size` (frame_size), else its scale
    of the frame's size."""
    return tuple(entry["size"]) if "size" in entry else scaled(size, entry["scale"])


def external_inputs(frame: dict, size: tuple[int, int], seed: int = 0) -> dict[str, np.ndarray]:
    """Each external resource, generated as validation generates an input of its kind (a
    fixed-size one at its own size)."""
    ext = [r for r in frame["resources"] if r["external"]]
    specs = {r["name"]: Input(r["name"], r["kind"], format=r["format"], scale=r["scale"])
             for r in ext if "size" not in r}
    out = make_inputs(specs, size, seed)
    for r in ext:
        if "size" in r:
            out |= make_inputs({r["name"]: Input(r["name"], r["kind"], format=r["format"])},
                               tuple(r["size"]), seed)
    return out


@dataclass
class ResourceResult:
    name: str
    pass_id: str
    technique: str
    tolerance: float            # the technique's own (isolated gate)
    gain: float                 # its declared input gain
    chain: list[str]            # the produced resources it is computed from, nearest first
    isolated: dict[str, Metrics] = field(default_factory=dict)   # target -> metrics
    chained: dict[str, Metrics] = field(default_factory=dict)    # gated by the chain bound
    input_error: dict[str, float] = field(default_factory=dict)  # target -> measured

    @property
    def ok(self) -> bool:
        return all(m.ok for m in list(self.isolated.values()) + list(self.chained.values()))

    def to_json(self) -> dict:
        return {"resource": self.name, "pass": self.pass_id, "technique": self.technique,
                "tolerance": self.tolerance, "input_gain": self.gain, "chain": self.chain,
                "ok": self.ok, "input_error": self.input_error,
                "isolated": {t: m.to_json() for t, m in self.isolated.items()},
                "chained": {t: m.to_json() for t, m in self.chained.items()}}


@dataclass
class FrameReport:
    scene: str
    size: tuple[int, int]
    outputs: dict[str, str]              # frame output -> resource
    resources: list[ResourceResult]
    backends: dict[str, str]             # target -> "ok" | "skipped: why" | "error: why"
    devices: dict[str, str] = field(default_factory=dict)
    images: dict[str, dict[str, np.ndarray]] = field(default_factory=dict, repr=False)
    seconds: float = 0.0
    seed: int = 0

    @property
    def ran(self) -> list[str]:
        return [t for t, s in self.backends.items() if s == "ok"]

    @property
    def ok(self) -> bool:
        return bool(self.ran) and all(r.ok for r in self.resources) and not any(
            s.startswith("error") for s in self.backends.values())

    def to_json(self) -> dict:
        return {"scene": self.scene, "size": list(self.size), "seed": self.seed,
                "ok": self.ok, "outputs": self.outputs, "backends": self.backends,
                "devices": self.devices, "seconds": round(self.seconds, 3),
                "resources": [r.to_json() for r in self.resources]}


def _entries(pack: Pack) -> dict[tuple[str, str, str], PackEntry]:
    return {(e.variant.material, e.variant.slot, e.variant.target.name): e for e in pack.entries}


def _any_target(entries: dict) -> dict[tuple[str, str], PackEntry]:
    """(material, slot) -> one target's entry: what the reference and the declarations read
    (the same technique and parameters on every target)."""
    return {(m, s): e for (m, s, _), e in entries.items()}


def _run_reference(entry: PackEntry, inputs: dict) -> dict[str, np.ndarray]:
    t = entry.variant.technique
    return REFERENCES[t.name](inputs, param_values(entry.variant))


def _run_backend(runner, entry: PackEntry, inputs: dict, size) -> dict[str, np.ndarray]:
    req = request_for(entry.variant, entry.source, inputs, size, entry.binary)
    if entry.variant.technique.filters_linearly:
        req = replace(req, defines=[EXACT_FILTERING])
    return runner.run(req)


def run_chain(frame: dict, entries: dict, target: str | None, externals: dict,
              size: tuple[int, int], runner=None, feed: dict | None = None):
    """Run the frame's passes in order. target None: the float64 references. Returns
    (raw outputs by resource, stored values by resource); with `feed` (a chain's stored
    values) every pass reads those instead of this chain's own (the isolated runs)."""
    formats = {r["name"]: r["format"] for r in frame["resources"]}
    stored, raw = dict(externals), {}
    any_target = _any_target(entries)
    for p in frame["passes"]:
        key = (p["material"], p["slot"])
        entry = any_target[key] if target is None else entries[key + (target,)]
        source = feed if feed is not None else stored
        inputs = {i: source[r] for i, r in p["reads"].items()}
        psize = sized(p, size)
        out = (_run_reference(entry, inputs) if target is None
               else _run_backend(runner, entry, inputs, psize))
        for o, r in p["writes"].items():
            raw[r] = np.asarray(out[o])
            stored[r] = quantize(raw[r], formats[r])
    return raw, stored


def input_errors(frame: dict, stored: dict, ref_stored: dict) -> dict[str, float]:
    """Per pass id: the largest difference between what a chain stored in its inputs and
    what the reference chain stored there (0 for external inputs: both read the same)."""
    return {p["id"]: max((float(np.max(np.abs(stored[r].astype(np.float64) - ref_stored[r])))
                          for r in p["reads"].values()), default=0.0)
            for p in frame["passes"]}


def validate_frame(pack: Pack, size: tuple[int, int] | None = None,
                   targets: list[str] | None = None, seed: int = 0,
                   devices: dict[str, str] | None = None) -> FrameReport:
    if pack.frame is None:
        raise fail(f"scene '{pack.scene}' declares no frame outputs: there is no frame to "
                   f"validate", hint="add `output NAME = material.slot.output` to the scene "
                   "(docs/dsl.md, Frame outputs), or validate without --frame",
                   code="E-no-frame")
    t0 = time.perf_counter()
    frame, size = pack.frame, tuple(size or pack.resolution)
    m = frame.get("size_multiple", 1)
    if size[0] % m or size[1] % m:
        up = tuple(-(-x // m) * m for x in size)
        raise fail(f"the frame of scene '{pack.scene}' runs at {size[0]}x{size[1]}, but its "
                   f"resources are exact fractions of the frame's size only at multiples of "
                   f"{m} (the smallest is 1/{m} of it)", hint=f"use --size {up[0]}x{up[1]}",
                   code="E-size")
    entries, cat = _entries(pack), techniques()
    externals = external_inputs(frame, size, seed)
    ref_raw, ref_stored = run_chain(frame, entries, None, externals, size)
    producers = {r["name"]: r["producer"] for r in frame["resources"]}
    any_target, results = _any_target(entries), []
    for p in frame["passes"]:
        t = cat[p["technique"]]
        gain = t.tolerance.gain(param_values(any_target[p["material"], p["slot"]].variant))
        for o, r in p["writes"].items():
            results.append(ResourceResult(r, p["id"], t.name,
                                          _tolerance(t.tolerance.max_abs, pack.error_budget),
                                          gain, _chain(frame, r, producers)))
    report = FrameReport(pack.scene, size, {o["name"]: o["resource"] for o in frame["outputs"]},
                         results, {}, seed=seed)
    report.images["reference"] = ref_raw
    planned = {e.variant.target.name: e.variant.target for e in pack.entries}
    for target in [t for t in sorted(planned) if targets is None or t in targets]:
        missing = [p["id"] for p in frame["passes"]
                   if (p["material"], p["slot"], target) not in entries]
        if missing:
            report.backends[target] = (f"skipped: {target} has no form of "
                                       f"{', '.join(missing)}")
            continue
        try:
            runner = get_runner(planned[target].runner, (devices or {}).get(target))
        except BackendUnavailable as err:
            report.backends[target] = f"skipped: {err}"
            continue
        try:
            raw, stored = run_chain(frame, entries, target, externals, size, runner)
            iso, _ = run_chain(frame, entries, target, externals, size, runner, feed=ref_stored)
        except Exception as err:   # a compile or run failure of this backend, not the others'
            report.backends[target] = f"error: {type(err).__name__}: {str(err)[:300]}"
            continue
        report.backends[target] = "ok"
        report.devices[target] = runner.describe()
        report.images[target] = raw
        errors = input_errors(frame, stored, ref_stored)
        for res in results:
            ch = cat[res.technique].outputs[res.name.rsplit(".", 1)[1]].channels
            res.input_error[target] = errors[res.pass_id]
            bound = res.tolerance + res.gain * errors[res.pass_id]
            res.isolated[target] = compare(iso[res.name], ref_raw[res.name], res.tolerance, ch)
            res.chained[target] = compare(raw[res.name], ref_raw[res.name], bound, ch)
    report.seconds = time.perf_counter() - t0
    return report


def _chain(frame: dict, resource: str, producers: dict) -> list[str]:
    passes = {p["id"]: p for p in frame["passes"]}
    seen, todo = [], [resource]
    while todo:
        pid = producers.get(todo.pop(0))
        if pid is None:
            continue
        for up in passes[pid]["reads"].values():
            if producers.get(up) is not None and up not in seen:
                seen.append(up)
                todo.append(up)
    return seen


def markdown(report: FrameReport) -> str:
    """One row per resource: per backend the isolated and the chained worst error, and the
    chained run's input error (what the chain bound multiplies by the gain)."""
    ran = report.ran
    head = ["resource", "pass", "tolerance", "gain"] + \
        [f"{t} isolated / chained (inputs off by)" for t in ran] + ["from"]
    rows = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    outs = {r: n for n, r in report.outputs.items()}
    for r in report.resources:
        name = f"**{r.name}** (output `{outs[r.name]}`)" if r.name in outs else r.name
        cells = [name, r.technique, f"{r.tolerance:.1e}", f"{r.gain:g}"]
        for t in ran:
            i, c = r.isolated[t], r.chained[t]
            mark = "" if (i.ok and c.ok) else " FAIL"
            cells.append(f"{i.max_abs:.1e} / {c.max_abs:.1e} ({r.input_error[t]:.1e}){mark}")
        cells.append(" <- ".join(r.chain) or "externals")
        rows.append("| " + " | ".join(cells) + " |")
    return "\n".join(rows)
