"""Technique declarations: parameters, inputs, outputs, tolerances, seed slides.

Each technique is a folder ``techniques/<name>/`` holding ``technique.toml`` (this data) and
``main.j2`` (its target-neutral body). The declaration is the one place that drives the DSL
checker, the generated uniforms, the manifest, the validation inputs and ``shadergen list``.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

from .errors import fail
from .resources import subfolders, technique_roots, techniques_root

# Parameter types and how many float components each carries.
PARAM_COMPONENTS = {"float": 1, "int": 1, "bool": 1, "vec2": 2, "vec3": 3, "vec4": 4, "color": 3}


@dataclass(frozen=True)
class Param:
    name: str
    type: str
    default: object
    range: tuple[float, float] | None = None
    unit: str = ""
    doc: str = ""
    uniform: bool = False        # may the DSL make it a run-time uniform?
    # a list parameter read item by item up to an int parameter's value (technique.toml
    # `count = "waves"`): it must hold at least that many items (count_problem)
    count: str = ""

    def problem(self, value) -> str | None:
        """Why `value` (from the API or a pack manifest, not the DSL, which checks its own
        syntax tree) is not a valid value of this parameter, or None."""
        n = PARAM_COMPONENTS.get(self.type)
        if n is None and self.type.startswith("list<float"):    # a list of numbers
            bad = [c for c in value if self._bad_number(c)] if \
                isinstance(value, (list, tuple)) and value else [value]
            return None if not bad else (
                f"{self.name} = {value!r}: {bad[0]!r} is not a number"
                + (f" in [{self.range[0]:g}, {self.range[1]:g}]" if self.range else ""))
        if n is None:                   # enum / list / record: checked by the DSL only
            return None
        if self.type == "bool":
            return None if isinstance(value, bool) else f"{self.name} is a bool"
        comps = value if isinstance(value, (list, tuple)) else [value]
        if len(comps) != n or not all(isinstance(c, (int, float)) and
                                      not isinstance(c, bool) and math.isfinite(c)
                                      for c in comps):
            article = "an" if self.type == "int" else "a"
            return f"{self.name} = {value!r} is not {article} {self.type}"
        if self.type == "int" and not isinstance(comps[0], int):
            return f"{self.name} = {value!r} is not an int"
        if self.range and not all(self.range[0] <= c <= self.range[1] for c in comps):
            return (f"{self.name} = {value!r} is outside its range "
                    f"[{self.range[0]:g}, {self.range[1]:g}]{' ' + self.unit if self.unit else ''}")
        return None

    def _bad_number(self, c) -> bool:
        return not (isinstance(c, (int, float)) and not isinstance(c, bool) and math.isfinite(c)
                    and (not self.range or self.range[0] <= c <= self.range[1]))

    def count_problem(self, value, values: dict) -> str | None:
        """Why list `value` is shorter than its `count` parameter's value in `values` (the
        use's parameters), or None."""
        if not self.count or self.count not in values:
            return None
        need = int(values[self.count])
        if isinstance(value, (list, tuple)) and len(value) < need:
            return (f"{self.name} has {len(value)} item(s) but {self.count} = {need} reads "
                    f"{need}: give at least {need}, or lower {self.count}")
        return None

    def to_json(self) -> dict:
        return {"name": self.name, "type": self.type, "default": self.default,
                "range": list(self.range) if self.range else None, "unit": self.unit,
                "uniform": self.uniform, "doc": self.doc}


@dataclass(frozen=True)
class Input:
    """A texture the technique reads (a G-buffer channel, a map, a back buffer)."""

    name: str
    kind: str                    # procedural generator in shadergen.inputs
    channels: int = 4
    format: str = "float32"      # float32 | float16 | unorm8: quantized alike on every backend
    filter: str = "nearest"      # nearest | linear
    scale: float = 1.0           # its size relative to the output (2 = twice as wide and high)
    doc: str = ""
    # a repeated pass's later instances read this kind instead ({prev}: the instance before)
    repeat_kind: str = ""
    # read by texture_size(), so a frame may bind it at any size: a fixed-size resource
    # (a pass with `frame_size`), whatever `scale` says for validating the pass alone
    any_size: bool = False

    def kind_for(self, n: int) -> str:
        """The kind instance `n` (1-based) of its technique reads (shadergen/frame.py)."""
        return self.repeat_kind.format(prev=n - 1) if n > 1 and self.repeat_kind else self.kind

    def to_json(self) -> dict:
        """What an engine binding it needs (shadergen list --json, the pack manifest)."""
        return {"name": self.name, "kind": self.kind, "channels": self.channels,
                "format": self.format, "filter": self.filter}


@dataclass(frozen=True)
class Output:
    name: str
    channels: int = 4
    doc: str = ""
    # how the frame stores it (an input of the same format reads it unchanged)
    format: str = "float32"
    # the input kind it is, in a frame: an input of that kind of the same material (or of any
    # material, for a scene pass) reads it instead of an external resource ({n}: the instance)
    provides: str = ""

    def provides_for(self, n: int) -> str:
        return self.provides.format(n=n)

    def to_json(self) -> dict:
        return {"name": self.name, "channels": self.channels, "format": self.format}


@dataclass(frozen=True)
class Tolerance:
    max_abs: float
    reason: str
    max_abs_cross: float | None = None   # GLSL vs OpenCL; defaults to max_abs
    # how far the outputs move per unit change of the inputs (the sum of |d out / d in| over
    # the inputs): the frame's chain bound (frame_validate.py); 1 for filters, lerps, blends;
    # "k * param" where it scales with a parameter
    input_gain: float | str = 1.0
    # true: an error is judged relative above magnitude 1, |c - r| / max(1, |r|), for outputs
    # far above 1 (metres, HDR): float32's error is relative (the stress always judges so)
    relative: bool = False

    def gain(self, params: dict) -> float:
        if not isinstance(self.input_gain, str):
            return float(self.input_gain)
        k, name = (s.strip() for s in self.input_gain.split("*"))
        return float(k) * float(params[name])

    @property
    def cross(self) -> float:
        return self.max_abs if self.max_abs_cross is None else self.max_abs_cross


@dataclass(frozen=True)
class Quality:
    """A quality knob ([quality.<param>]): the settings worth trying and the one taken as
    truth when measuring what the others give up (`shadergen tune`)."""

    values: tuple
    truth: object
    doc: str = ""
    # why the shipped default is not on the measured Pareto front, where it is not
    # (docs/bench.md: every default is on the front or says why)
    why_default: str = ""
    # "truth": each setting approximates the truth (taps, lobes), its error is against the
    # truth's reference; "setting": a content knob (water_gerstner's waves: fewer waves are
    # another sea, not a cheaper one), each setting against its own reference
    against: str = "truth"

    @property
    def content(self) -> bool:
        return self.against == "setting"


@dataclass(frozen=True)
class Technique:
    name: str
    title: str
    category: str
    slot: str                    # which material slot it fills (DSL: `slot = technique(...)`)
    models: tuple[str, ...]      # base material models that may use it
    seed_slides: tuple[int, ...]
    params: dict[str, Param]
    inputs: dict[str, Input]
    outputs: dict[str, Output]
    tolerance: Tolerance
    summary: str = ""
    stage: str = ""              # "comp": a compute pass where the target has one ([entries]);
                                 # "vert": a vertex program over a mesh (docs/geometry.md)
    # [geometry] of a vertex technique: which input is the mesh (its vertex buffer), which
    # output is the world position gl_Position is projected from, the mesh generator and the
    # pipeline state of the pass drawing it (shadergen/geometry.py reads it)
    geometry: dict = field(default_factory=dict)
    requires: tuple[str, ...] = ()   # scene passes it reads the output of (built once a scene)
    quality: dict = field(default_factory=dict)   # param -> Quality (its cost/accuracy knobs)
    min_size: tuple[int, int] = (1, 1)   # smallest output (w, h) its neighbourhoods make sense at
    repeat: int = 1              # instances a frame runs, each reading the one before (pyramid)
    repeat_scale: float = 1.0    # instance n runs at repeat_scale ** n of the frame's size
    # (w, h) its passes run at in a frame whatever the frame's resolution (the 256x256
    # Navier-Stokes grid); None: a scale of the frame (shadergen/frame.py)
    frame_size: tuple[int, int] | None = None
    # camera quantity -> the parameter carrying it ([camera]; shadergen/camera.py)
    camera: dict = field(default_factory=dict)
    folder: Path = field(default=Path("."), compare=False)

    @property
    def filters_linearly(self) -> bool:
        """Reads an input through the linear filter: validation runs it in both filtering
        forms (docs/validation.md, "Texture filtering")."""
        return any(i.filter == "linear" for i in self.inputs.values())

    @property
    def template_path(self) -> Path:
        """The body of the entry point: reads inputs, writes sg_out_<output>."""
        return self.folder / "main.j2"

    @property
    def functions_path(self) -> Path:
        """Optional file-scope helper functions, emitted before the entry point."""
        return self.folder / "functions.j2"

    def to_json(self, targets: list[str]) -> dict:
        return {
            "name": self.name, "title": self.title, "category": self.category,
            "slot": self.slot, "models": list(self.models),
            "seed_slides": list(self.seed_slides), "summary": self.summary,
            "parameters": [p.to_json() for p in self.params.values()],
            "inputs": [i.to_json() for i in self.inputs.values()],
            "outputs": [o.to_json() for o in self.outputs.values()],
            "targets": targets, "requires": list(self.requires),
            "quality": {n: {"values": list(q.values), "truth": q.truth, "against": q.against}
                        for n, q in self.quality.items()},
            "tolerance": {"max_abs": self.tolerance.max_abs, "reason": self.tolerance.reason},
        }


def _load_user(folder: Path) -> Technique:
    """A -I technique: a malformed technique.toml is the user's error (exit 2), not a bug."""
    try:
        return _load(folder)
    except (KeyError, TypeError, ValueError) as e:
        raise fail(f"{folder / 'technique.toml'}: not a valid technique declaration "
                   f"({type(e).__name__}: {e})", code="E-include")


def _load(folder: Path) -> Technique:
    data = tomllib.loads((folder / "technique.toml").read_text(encoding="utf-8"))
    if "params_from" in data:
        # the parameters of a sibling technique whose body this one includes (a vertex form
        # of a full-screen pass): declared once, so a change there flows through
        other = folder.parent / data["params_from"] / "technique.toml"
        shared = tomllib.loads(other.read_text(encoding="utf-8")).get("params", {})
        data["params"] = {**shared, **data.get("params", {})}
    # a parameter without a default is required: the DSL reports E-missing-arg
    params = {n: Param(name=n, type=p["type"], default=p.get("default"),
                       range=tuple(p["range"]) if "range" in p else None,
                       unit=p.get("unit", ""), doc=p.get("doc", ""),
                       uniform=p.get("uniform", False), count=p.get("count", ""))
              for n, p in data.get("params", {}).items()}
    inputs = {n: Input(name=n, **i) for n, i in data.get("inputs", {}).items()}
    outputs = {n: Output(name=n, **o) for n, o in data.get("outputs", {}).items()}
    return Technique(
        name=data["name"], title=data["title"], category=data["category"], slot=data["slot"],
        models=tuple(data["models"]), seed_slides=tuple(data["seed_slides"]),
        params=params, inputs=inputs, outputs=outputs,
        tolerance=Tolerance(**data["tolerance"]), summary=data.get("summary", ""),
        stage=data.get("stage", ""), geometry=dict(data.get("geometry", {})),
        requires=tuple(data.get("requires", ())),
        quality={n: Quality(tuple(q["values"]), q["truth"], q.get("doc", ""),
                         q.get("default_off_front", ""), q.get("against", "truth"))
                 for n, q in data.get("quality", {}).items()},
        min_size=tuple(data.get("min_size", (1, 1))), repeat=data.get("repeat", 1),
        repeat_scale=data.get("repeat_scale", 1.0),
        frame_size=tuple(data["frame_size"]) if "frame_size" in data else None,
        camera=dict(data.get("camera", {})), folder=folder)


@functools.cache
def techniques() -> dict[str, Technique]:
    """Every declared technique, by name, in sorted order."""
    found = {}
    for root in technique_roots():
        builtin = root == techniques_root()
        for folder in subfolders(root):
            if (folder / "technique.toml").is_file():
                t = _load(folder) if builtin else _load_user(folder)
                if t.name != folder.name:
                    why = (f"{folder}/technique.toml declares name {t.name!r}; "
                           f"it must match its folder")
                    if builtin:
                        raise RuntimeError(why)
                    raise fail(why, code="E-include")
                if t.name in found:     # a user technique never silently replaces another
                    raise fail(f"technique {t.name!r} is declared twice: in {found[t.name].folder}"
                               f" and in {folder}", hint="rename the -I technique (its folder "
                               "and technique.toml name)", code="E-include")
                found[t.name] = t
    return found
