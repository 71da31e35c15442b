"""The checked, resolved program: what the plan and the generators consume.

Every technique parameter is present (defaults filled in), typed, range-checked, and marked
constant (folded into the source) or uniform (supplied at run time).
"""
from __future__ import annotations

from dataclasses import dataclass, field

from .errors import Span

# The talk's material kinds; a technique may declare more (dsl.checker.known_models).
MODELS = ("opaque", "skin", "hair", "water", "glass", "translucent", "semi_transparent")
DEFAULT_RESOLUTION = (128, 128)


@dataclass
class ParamValue:
    name: str
    type: str
    value: object              # float | int | bool | list[float]
    uniform: bool = False
    span: Span | None = None   # None when the declaration's default was used
    binding: str | None = None  # the material's `uniform`/`const` declaration feeding it
    # `auto` / `auto(budget)`: the plan sets `value` (shadergen/quality.py); until then it is
    # the knob's truth. The budget: the given number, or None for the scene's error_budget.
    auto: Auto | None = None

    def to_json(self) -> dict:
        d = {"type": self.type, "value": self.value, "uniform": self.uniform}
        if self.binding:
            d["binding"] = self.binding
        if self.auto:
            d["auto"] = {"budget": self.auto.budget}
        return d


@dataclass(frozen=True)
class Auto:
    """A quality knob written `auto`: the cheapest setting whose float64 error against the
    knob's truth is within `budget` (None: the scene's error_budget)."""
    budget: float | None
    span: Span | None = None


@dataclass
class TechniqueUse:
    slot: str
    technique: str
    params: dict[str, ParamValue]
    span: Span | None = None

    def to_json(self) -> dict:
        return {"slot": self.slot, "technique": self.technique,
                "params": {k: v.to_json() for k, v in sorted(self.params.items())}}


@dataclass
class Material:
    name: str
    model: str
    uses: list[TechniqueUse]
    span: Span | None = None
    uniforms: dict[str, str | None] = field(default_factory=dict)  # declared: name -> type
    file: str = ""             # the .sg file that declares it (an import, or the root)

    def to_json(self) -> dict:
        d = {"name": self.name, "model": self.model, "uses": [u.to_json() for u in self.uses]}
        if self.uniforms:
            d["uniforms"] = dict(sorted(self.uniforms.items()))
        return d


@dataclass
class FrameOutput:
    """`output NAME = material.slot.output`: a resource the engine reads from the frame."""
    name: str
    material: str
    slot: str
    output: str
    span: Span | None = None

    @property
    def resource(self) -> str:
        return f"{self.material}.{self.slot}.{self.output}"

    def to_json(self) -> dict:
        return {"name": self.name, "resource": self.resource}


@dataclass
class Scene:
    name: str
    file: str
    materials: list[Material]
    targets: list[str]
    resolution: tuple[int, int] = DEFAULT_RESOLUTION
    settings: dict = field(default_factory=dict)
    span: Span | None = None
    outputs: list[FrameOutput] = field(default_factory=list)   # the frame's; none: no frame

    def to_json(self) -> dict:
        d = {"name": self.name, "targets": self.targets, "resolution": list(self.resolution),
             "settings": self.settings, "materials": [m.to_json() for m in self.materials]}
        if self.outputs:
            d["outputs"] = [o.to_json() for o in self.outputs]
        return d


@dataclass
class Program:
    file: str
    scenes: list[Scene]
    warnings: list = field(default_factory=list)
    sources: dict[str, str] = field(default_factory=dict, repr=False)  # file -> text
    imports: list[str] = field(default_factory=list)   # imported files, load order

    def scene(self, name: str | None) -> Scene:
        from .errors import fail
        if name is None:
            return self.scenes[0]
        for s in self.scenes:
            if s.name == name:
                return s
        raise fail(f"no scene named {name!r} in {self.file}",
                   hint="scenes here: " + ", ".join(s.name for s in self.scenes))

    def to_json(self) -> dict:
        return {"file": self.file, "imports": self.imports,
                "scenes": [s.to_json() for s in self.scenes]}
