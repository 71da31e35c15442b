"""What a scene needs, as explicit data: one Variant per (material, technique use, target).

Nothing outside the plan is generated: techniques no material uses, targets the scene does not
ask for, and parameters folded into constants never reach a source file. Scene passes that
techniques `require` (the back-buffer pyramid that glass, glossy reflection and translucency
read) are planned once per scene, however many materials read them.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from . import ir
from .catalog import Technique, techniques
from .errors import Span, fail
from .target import Target, targets


@dataclass
class Variant:
    material: str
    slot: str
    technique: Technique
    target: Target
    params: dict[str, ir.ParamValue]
    span: Span | None = None
    precision: str = "high"      # the scene's precision mode (precision_modes.py)

    @property
    def entry(self) -> str:
        return f"sg_{self.material}_{self.slot}"

    @property
    def file(self) -> str:
        return f"{self.material}/{self.slot}.{self.target.file_ext_for(self.stage)}"

    @property
    def stage(self) -> str:
        """The stage it is generated and run as: the technique's (e.g. a compute pass) where
        the target has an entry point for it, else the target's default."""
        return self.target.stage_for(self.technique.stage)

    @property
    def uniforms(self) -> list[ir.ParamValue]:
        return [p for _, p in sorted(self.params.items()) if p.uniform]

    @property
    def constants(self) -> list[ir.ParamValue]:
        return [p for _, p in sorted(self.params.items()) if not p.uniform]

    def to_json(self) -> dict:
        return {"material": self.material, "slot": self.slot,
                "technique": self.technique.name, "target": self.target.name,
                "file": self.file, "entry": self.entry,
                "constants": {p.name: p.value for p in self.constants},
                "uniforms": {uniform_name(p.name): p.value for p in self.uniforms}}


def uniform_name(param: str) -> str:
    return f"u_{param}"


@dataclass
class Plan:
    scene: ir.Scene
    variants: list[Variant]
    # one line per target that the scene asks for but that lacks some of its techniques
    # (target.toml `techniques`): those variants are not planned
    notes: list[str] = field(default_factory=list)
    frame: object = None         # frame.Frame when the scene declares frame outputs
    choices: list = field(default_factory=list)   # quality.Choice: each `auto` knob's setting

    @property
    def cost_table(self):
        """The cost table file the `auto` knobs were resolved with (a build input), or None."""
        from . import costs, quality
        return costs.path(quality.table_name(self.scene)) if self.choices else None

    @property
    def techniques(self) -> list[str]:
        return sorted({v.technique.name for v in self.variants})

    @property
    def targets(self) -> list[str]:
        """The targets planned (the scene's, less those a --target filter left out)."""
        planned = {v.target.name for v in self.variants}
        return [t for t in self.scene.targets if t in planned]

    def to_json(self) -> dict:
        d = {"scene": self.scene.name, "targets": self.targets,
             "resolution": list(self.scene.resolution), "techniques": self.techniques,
             "variants": [v.to_json() for v in self.variants]}
        if self.frame is not None:
            d["frame"] = self.frame.to_json()
        if self.choices:
            d["auto"] = [c.to_json() for c in self.choices]
        return d


# Scene passes are planned under this name: a DSL keyword, so no material can take it.
SCENE_PASS = "scene"


def _scene_passes(scene: ir.Scene) -> list[tuple[str, object]]:
    """(technique, span of the first use that needs it) for each required pass that no
    material of the scene already provides, in first-need order (transitively)."""
    cat = techniques()
    provided = {u.technique for m in scene.materials for u in m.uses}
    needed: dict[str, object] = {}
    todo = [(r, u.span) for m in scene.materials for u in m.uses
            for r in cat[u.technique].requires]
    while todo:
        name, span = todo.pop(0)
        if name not in provided and name not in needed:
            needed[name] = span
            todo += [(r, span) for r in cat[name].requires]
    return list(needed.items())


def select(variants: list, materials=(), techniques_=()) -> list:
    """The variants (or pack entries, which carry one) of these materials and techniques
    (empty: all), with the scene passes they read (a `requires`, transitively); unknown
    names are an error naming what there is."""
    def var(x):
        return getattr(x, "variant", x)
    have_m = sorted({var(x).material for x in variants} - {SCENE_PASS})
    have_t = sorted({var(x).technique.name for x in variants})
    for flag, asked, have in (("--material", materials, have_m), ("--technique", techniques_,
                                                                  have_t)):
        unknown = sorted(set(asked) - set(have))
        if unknown:
            raise fail(f"{flag} {', '.join(unknown)}: not in this scene",
                       hint="it has: " + ", ".join(have), code="E-select")
    def chosen(v) -> bool:
        if v.material == SCENE_PASS:     # a scene pass is chosen by its technique alone
            return bool(techniques_) and not materials and v.technique.name in techniques_
        return ((not materials or v.material in materials)
                and (not techniques_ or v.technique.name in techniques_))
    kept = [x for x in variants if chosen(var(x))]
    cat, needed = techniques(), set()
    todo = [r for x in kept for r in var(x).technique.requires]
    while todo:
        name = todo.pop()
        if name not in needed:
            needed.add(name)
            todo += list(cat[name].requires)
    kept_ids = {id(x) for x in kept}      # by identity: comparing dataclasses is quadratic
    return [x for x in variants if id(x) in kept_ids or
            (var(x).material == SCENE_PASS and var(x).technique.name in needed)]


def make_plan(scene: ir.Scene, only_targets: list[str] | None = None) -> Plan:
    """Every variant the scene needs; with frame outputs, less the passes none of them reads
    (culled: `check --plan` lists each with why)."""
    from .frame import build_frame
    from .quality import resolve
    choices = resolve(scene)         # `auto` knobs first: the frame and variants see the values
    cat, tgt = techniques(), targets()
    frame = build_frame(scene)
    names = [t for t in scene.targets if only_targets is None or t in only_targets]
    mode = scene.settings.get("precision", "high")
    variants = [Variant(m.name, u.slot, cat[u.technique], tgt[t], u.params, u.span, mode)
                for m in scene.materials for u in m.uses for t in names]
    for name, span in _scene_passes(scene):
        t = cat[name]
        defaults = {n: ir.ParamValue(n, p.type, p.default) for n, p in t.params.items()}
        variants += [Variant(SCENE_PASS, t.slot, t, tgt[tn], defaults, span, mode)
                     for tn in names]
    # a target emits only the techniques it has a form of (Target.emits): the rest is noted
    notes = []
    for tn in names:
        lacking = sorted({v.technique.name for v in variants
                          if v.target.name == tn and not v.target.emits(v.technique.name)})
        # a vertex program where the target has no vertex entry point: said as such
        staged = [n for n in lacking if cat[n].stage == "vert" and
                  "vert" not in tgt[tn].stages]
        listed = [n for n in lacking if n not in staged]
        if listed:
            notes.append(f"target {tn} has no form of {', '.join(listed)}: not emitted for "
                         f"{tn} (targets/{tgt[tn].folder.name}/target.toml `techniques`)")
        if staged:
            notes.append(f"target {tn} has no vertex stage for {', '.join(staged)}: not "
                         f"emitted for {tn} (docs/geometry.md)")
    if frame is not None:
        live = {(p.material, p.slot) for p in frame.passes}
        variants = [v for v in variants if (v.material, v.slot) in live]
    return Plan(scene, [v for v in variants if v.target.emits(v.technique.name)], notes, frame,
                choices)
