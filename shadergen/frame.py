"""The frame graph: a scene's passes chained through the resources they read and write.

A scene that declares `output NAME = material.slot.output` has a frame. Its passes are the
material uses and the scene passes they `require`; a repeated technique (`repeat = 3`: the
back-buffer pyramid) is that many pass instances. Wiring comes from the declarations, not
from names: an input reads the output of another pass of the same material whose
`provides` is the input's kind, else a scene pass's, else it is an external resource of that
kind (what the engine provides: G-buffer, depth, back buffer, lights), shared by every pass
that reads the kind. Each resource has a format (the producer's output format, or the
readers'), a scale relative to the frame's resolution (instance n of a repeated pass runs
at `repeat_scale ** n` of the frame's size; any other pass at the size its readers read its
outputs at, or the frame's size when nothing reads them), a clear value (0) and is sampled
with each reader's filter. An external resource is one per kind and size (`kind@0.5`). A
technique declaring `frame_size = [w, h]` runs at that size whatever the frame's resolution
(the Navier-Stokes grid), and so do its outputs and the externals it reads (`kind@256x256`);
a pass reading such a resource through an input not declared `any_size` runs at its size
too; only an input declared `any_size` (read through texture_size or normalized uv) may read
it from a pass of another size.

Passes are ordered from their reads (a cycle is an error) and passes whose outputs no frame
output needs are culled, with the reason kept for `check --plan`. A read whose format or
scale does not match what writes it is a located error (exit 2).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction

from . import ir
from .catalog import Technique, techniques
from .errors import Span, fail

SCENE_MATERIAL = "scene"      # plan.SCENE_PASS: scene passes' material
CLEAR = [0.0, 0.0, 0.0, 0.0]


@dataclass
class Resource:
    name: str                  # "<pass>.<output>", or an external one's kind
    format: str
    scale: float               # of the frame's resolution (0.5: half as wide and high)
    producer: str | None = None   # the pass writing it; None: external (the engine's)
    kind: str = ""             # the input kind it is (an external's generator)
    size: tuple[int, int] | None = None   # fixed (w, h) whatever the frame's size (scale 1)

    def to_json(self) -> dict:
        return {"name": self.name, "format": self.format, "scale": self.scale,
                "producer": self.producer, "kind": self.kind, "clear": CLEAR,
                "external": self.producer is None} | _fixed(self.size)


@dataclass
class Pass:
    id: str                    # "<material>.<slot>", "<material>.<slot>[n]" for instance n
    material: str
    slot: str
    technique: Technique
    instance: int              # 1.. for a repeated technique, else 1
    scale: float
    reads: dict[str, str] = field(default_factory=dict)    # input -> resource
    writes: dict[str, str] = field(default_factory=dict)   # output -> resource
    span: Span | None = None
    size: tuple[int, int] | None = None   # its technique's frame_size (then scale is 1)

    def to_json(self) -> dict:
        return {"id": self.id, "material": self.material, "slot": self.slot,
                "technique": self.technique.name, "instance": self.instance,
                "scale": self.scale, "reads": self.reads,
                "writes": self.writes} | _fixed(self.size)


def _fixed(size) -> dict:
    """The manifest's `size` of a fixed-size pass or resource (absent for the others, whose
    size is their scale of the frame's)."""
    return {} if size is None else {"size": list(size)}


@dataclass
class Frame:
    passes: list[Pass]                    # in execution order
    resources: dict[str, Resource]
    outputs: list[ir.FrameOutput]
    culled: list[tuple[str, str]]         # (pass id, why)

    @property
    def size_multiple(self) -> int:
        """What the frame's width and height must be multiples of, so that every resource's
        size is exactly its scale of them (the pyramid's 1/8 level: 8)."""
        m = 1
        for r in self.resources.values():
            if r.size is not None:           # fixed: no fraction of the frame's size
                continue
            m = math.lcm(m, Fraction(r.scale).limit_denominator(1 << 16).denominator)
        return m

    def to_json(self) -> dict:
        return {"size_multiple": self.size_multiple,
                "passes": [p.to_json() for p in self.passes],
                "resources": [r.to_json() for r in self.resources.values()],
                "outputs": [o.to_json() for o in self.outputs],
                "culled": [{"pass": p, "why": w} for p, w in self.culled]}


def _instances(scene: ir.Scene) -> list[Pass]:
    from .plan import _scene_passes      # the plan's one rule for which scene passes exist
    cat, out = techniques(), []
    uses = [(m.name, u.slot, cat[u.technique], u.span) for m in scene.materials for u in m.uses]
    uses += [(SCENE_MATERIAL, cat[n].slot, cat[n], span) for n, span in _scene_passes(scene)]
    for mat, slot, t, span in uses:
        for n in range(1, t.repeat + 1):
            pid = f"{mat}.{slot}" + (f"[{n}]" if t.repeat > 1 else "")
            out.append(Pass(pid, mat, slot, t, n, 1.0 if t.frame_size else t.repeat_scale ** n,
                            span=span, size=t.frame_size))
    return out


def build_frame(scene: ir.Scene) -> Frame | None:
    """The scene's frame graph, or None if it declares no frame output."""
    if not scene.outputs:
        return None
    passes = _instances(scene)
    providers: dict[tuple[str, str], list[str]] = {}     # (material, kind) -> resources
    for p in passes:
        for o in p.technique.outputs.values():
            p.writes[o.name] = f"{p.id}.{o.name}"
            if o.provides:
                providers.setdefault((p.material, o.provides_for(p.instance)), []).append(
                    p.writes[o.name])
    resources: dict[str, Resource] = {}
    by_id = {p.id: p for p in passes}
    # each input of each pass: (input, kind, the resource feeding it or None: external)
    wiring = {p.id: [(i, kind, src) for i in p.technique.inputs.values()
                     for kind, src in [_source(p, i, providers)]] for p in passes}
    readers: dict[str, list] = {}        # pass id -> (reading pass, its input)
    for q in passes:
        for i, _, src in wiring[q.id]:
            if src:
                readers.setdefault(_writer(src), []).append((q, i))
    order = _order(passes, wiring)
    for p in reversed(order):            # readers first: a pass runs at the size they read
        if p.technique.repeat == 1 and p.size is None:   # it at (when they agree; else
            # _check_read says so)
            wants = {q.scale * i.scale for q, i in readers.get(p.id, [])}
            if len(wants) == 1:
                p.scale = wants.pop()
    for p in order:                      # producers first: their scales are known
        if p.size is None and p.technique.repeat == 1:
            # a pass reading a fixed-size resource texel for texel runs at its size (the
            # RGBM8 encode of the 512x512 reflection)
            fixed = {tuple(max(1, round(d / i.scale)) for d in resources[src].size)
                     for i, _, src in wiring[p.id]
                     if src and resources[src].size is not None and not i.any_size}
            if len(fixed) == 1:
                p.size, p.scale = fixed.pop(), 1.0
        for i, kind, src in wiring[p.id]:
            want = p.scale * i.scale
            fixed = None if p.size is None else tuple(max(1, round(d * i.scale)) for d in p.size)
            # the engine provides each kind once per size it is read at
            name = (f"{kind}@{fixed[0]}x{fixed[1]}" if fixed else
                    kind if want == 1 else f"{kind}@{want:g}")
            r = resources[src] if src else resources.setdefault(
                name, Resource(name, i.format, 1.0 if fixed else want, None, kind, fixed))
            _check_read(p, i, r, want)
            p.reads[i.name] = r.name
        for o in p.technique.outputs.values():
            resources[p.writes[o.name]] = Resource(p.writes[o.name], o.format, p.scale, p.id,
                                                   o.provides_for(p.instance), p.size)
    for fo in scene.outputs:
        if fo.resource not in resources:     # the checker checked material, slot, output
            raise fail(f"frame output '{fo.name}' reads {fo.resource}, which no pass writes",
                       fo.span, code="E-frame")
    needed = _needed(scene.outputs, resources, by_id)
    culled = [(p.id, "no frame output reads what it writes ("
               + ", ".join(p.writes) + ")") for p in order if p.id not in needed]
    kept = [p for p in order if p.id in needed]
    for p in kept:       # per-vertex outputs are no images: the frame cannot chain them yet
        if p.technique.stage == "vert":
            raise fail(f"frame pass {p.id} is a geometry pass ({p.technique.name}: a vertex "
                       f"program); the frame does not chain geometry passes yet", p.span,
                       hint="validate it without --frame (shadergen validate runs its "
                            "geometry checks), or drop the frame output reading it "
                            "(docs/geometry.md)", code="E-frame")
    live = {r for p in kept for r in list(p.reads.values()) + list(p.writes.values())}
    return Frame(kept, {n: r for n, r in resources.items() if n in live}, list(scene.outputs),
                 culled)


def _writer(resource: str) -> str:
    """The pass that writes a produced resource ("<pass id>.<output>")."""
    return resource.rsplit(".", 1)[0]


def _source(p: Pass, i, providers) -> tuple[str, str | None]:
    """(kind, the resource that feeds input `i` of `p`, or None: an external of that kind):
    a pass of the same material providing the kind, else a scene pass providing it."""
    kind = i.kind_for(p.instance)
    found = [r for r in (providers.get((p.material, kind)) or
                         providers.get((SCENE_MATERIAL, kind)) or [])
             if not r.startswith(p.id + ".")]
    if len(found) > 1:
        raise fail(f"{p.id} input '{i.name}' ({kind}) could read any of {', '.join(found)}",
                   p.span, hint="one pass of a material may provide each kind", code="E-frame")
    return kind, found[0] if found else None


def _check_read(p: Pass, i, r: Resource, want: float) -> None:
    what = f"{p.id} input '{i.name}' reads {r.name}"
    if r.format != i.format:
        raise fail(f"{what}, a {r.format} resource, but {p.technique.name} declares it "
                   f"{i.format}", p.span, code="E-frame",
                   hint="the writer's [outputs] format and the reader's [inputs] format "
                        "must agree (technique.toml)")
    if r.size is not None or p.size is not None:
        fixed = None if p.size is None else tuple(max(1, round(d * i.scale)) for d in p.size)
        if r.size != fixed and not (r.size is not None and i.any_size):
            have = f"{r.size[0]}x{r.size[1]}" if r.size else f"scale {r.scale:g} of the frame"
            raise fail(f"{what} ({have}), but {p.technique.name} reads it at "
                       + (f"{fixed[0]}x{fixed[1]}" if fixed else f"scale {want:g}"),
                       p.span, code="E-frame",
                       hint="a fixed-size resource (frame_size) is read by passes of its size, "
                            "or by an input declared any_size (technique.toml)")
        return
    if abs(r.scale - want) > 1e-12:
        raise fail(f"{what} at scale {r.scale:g} of the frame, but {p.technique.name} runs "
                   f"at {p.scale:g} and reads it at {want:g}", p.span, code="E-frame",
                   hint="two readers of one resource must agree on its size")


def _order(passes: list[Pass], wiring: dict) -> list[Pass]:
    """Passes with every producer they read before them; a cycle is an error."""
    deps = {p.id: {_writer(src) for _, _, src in wiring[p.id] if src} for p in passes}
    by_id, done, out, stack = {p.id: p for p in passes}, set(), [], []

    def visit(pid: str) -> None:
        if pid in done:
            return
        if pid in stack:
            cycle = stack[stack.index(pid):] + [pid]
            raise fail("the frame's passes read each other in a cycle: " + " -> ".join(cycle),
                       by_id[pid].span, code="E-frame",
                       hint="a pass may not read, even through others, what it writes")
        stack.append(pid)
        for d in sorted(deps[pid]):
            visit(d)
        stack.pop()
        done.add(pid)
        out.append(by_id[pid])

    for p in passes:
        visit(p.id)
    return out


def _needed(outputs, resources: dict[str, Resource], by_id: dict[str, Pass]) -> set[str]:
    needed, todo = set(), [resources[o.resource].producer for o in outputs]
    while todo:
        pid = todo.pop()
        if pid is None or pid in needed:
            continue
        needed.add(pid)
        todo += [resources[r].producer for r in by_id[pid].reads.values()]
    return needed
