"""Render a Variant into target source: technique body (techniques/) inside the target's
prelude and entry point (targets/<t>/)."""
from __future__ import annotations

import dataclasses
import functools
from collections.abc import Mapping
from pathlib import Path

import jinja2
import jinja2.meta

from . import __version__, ir, precision_modes
from .bindings import SIZE_UNIFORM, glsl_type, uniform_block
from .errors import ExitCode, fail
from .plan import Variant, uniform_name
from .resources import targets_root, technique_roots
from .runners.base import with_defines
from .tables import ON_DEMAND as tables_on_demand
from .target import Target


@functools.cache
def _env() -> jinja2.Environment:
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader([str(r) for r in technique_roots()] +  # -I roots too
                                       [str(targets_root())]),
        undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True,
        keep_trailing_newline=True, autoescape=False, bytecode_cache=_bytecode_cache())


def _bytecode_cache() -> jinja2.BytecodeCache | None:
    """Compiled templates kept across processes (keyed by each template's source hash, so
    an edited one is compiled again): compiling them all costs a cold build ~110 ms."""
    from .buildcache import cache_dir
    folder = cache_dir() / "jinja"
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    return jinja2.FileSystemBytecodeCache(str(folder))


@functools.lru_cache(maxsize=4096)
def _rel(path) -> str:
    return path.relative_to(path.parents[1]).as_posix()


class _Items(list):
    """A list parameter's literals: spelled item by item (`p.name[i]`), never whole."""

    def __init__(self, name: str, items: list[str]):
        super().__init__(items)
        self.name = name

    def __str__(self) -> str:
        raise ValueError(f"list parameter {self.name} has no spelling as a whole: "
                         f"the template must spell its items, p.{self.name}[i]")


class _Spelled(Mapping):
    """`p.<name>` in a template: a constant's literal or a uniform's name, spelled when used
    (so a parameter only the template logic reads needs no spelling in the target); a
    `list<float, ...>` constant is the list of its items' literals (`p.amplitude[i]`)."""

    def __init__(self, v: Variant):
        self._v = v

    def __getitem__(self, name: str):
        pv = self._v.params[name]
        if pv.uniform:
            return uniform_name(name)
        if pv.type.startswith("list<float"):     # a list of numbers: a list of literals
            return _Items(name, [self._v.target.literal(x, "float") for x in pv.value])
        return self._v.target.literal(pv.value, pv.type)

    def __iter__(self):
        return iter(self._v.params)

    def __len__(self) -> int:
        return len(self._v.params)


def technique_text(v: Variant) -> tuple[str, str]:
    """The technique's body and file-scope functions for v, still in the dialect."""
    t, p = v.target, _Spelled(v)
    env = _env()
    ctx = dict(technique=v.technique, p=p, target=t.name, const_array=t.const_array,
               tables=tables_on_demand)
    body = env.get_template(_rel(v.technique.template_path)).render(**ctx)
    functions = ""
    if v.technique.functions_path.is_file():   # file-scope helpers (techniques/_lib/ too)
        functions = env.get_template(_rel(v.technique.functions_path)).render(**ctx)
    return body, functions


@functools.cache
def _file_and_references(name: str) -> tuple[Path, tuple[str, ...]]:
    """A template's file and the templates it includes or imports (parsed once a run)."""
    env = _env()
    source, filename, _ = env.loader.get_source(env, name)
    refs = jinja2.meta.find_referenced_templates(env.parse(source))
    return Path(filename), tuple(n for n in refs if n)


def template_files(v: Variant) -> list[Path]:
    """Every file v's source is generated from (for depfiles: a change to any of them
    changes the output): the templates, includes and imports followed, and the declarations
    whose values are folded in, technique.toml and the target.toml of the target and of
    every target it inherits."""
    return list(_template_files(
        (v.technique.template_path, v.technique.functions_path, v.target.prelude_path,
         v.target.entry_path_for(v.stage)),
        (v.technique.folder / "technique.toml",) +
        tuple(f / "target.toml" for f in v.target.lineage)))


@functools.cache      # one answer per technique, target and stage: not per variant
def _template_files(templates: tuple[Path, ...], declarations: tuple[Path, ...]
                    ) -> tuple[Path, ...]:
    todo = [_rel(p) for p in templates if p.is_file()]
    seen: dict[str, Path] = {}
    while todo:
        name = todo.pop()
        if name not in seen:
            seen[name], refs = _file_and_references(name)
            todo += refs
    return tuple(sorted(set(seen.values()) | {p for p in declarations if p.is_file()}))


def extra_bodies(v: Variant) -> list[dict]:
    """The target's extra evaluations of v's technique (target.toml `[extras.<technique>.
    <name>]`: `params` forced to constants, `values` a record of the body's locals to return;
    the C++ target's tangent basis of water_gerstner): name, body (in the target's spelling,
    renamed) and values, for its entry template. Empty for every other target."""
    out = []
    for name, conf in v.target.options.get("extras", {}).get(v.technique.name, {}).items():
        forced = {k: ir.ParamValue(k, v.technique.params[k].type, value)
                  for k, value in conf.get("params", {}).items()}
        body, _ = technique_text(dataclasses.replace(v, params={**v.params, **forced}))
        out.append({"name": name, "body": v.target.rename_calls(body.rstrip("\n")),
                    "values": dict(conf["values"])})
    return out


def render_variant(v: Variant) -> str:
    t = v.target
    try:
        body, functions = technique_text(v)
        return with_defines(render_source(
            t, body, v.entry, textures=list(v.technique.inputs),
            uniforms=[(uniform_name(u.name), u.type) for u in v.uniforms],
            outputs=list(v.technique.outputs), functions=functions,
            stage=v.stage, extras=extra_bodies(v), geometry=v.technique.geometry,
            header=f"generated by shadergen {__version__}: {v.technique.name} "
                   f"({t.language}); do not edit"),
            precision_modes.defines(v.precision))     # the scene's precision mode
    except (jinja2.TemplateError, ValueError) as e:
        raise fail(f"cannot generate {v.technique.name} for target {t.name}: {e}", v.span,
                   hint="this is a shadergen template bug; please report it",
                   exit_code=ExitCode.INTERNAL, code="E-render")


def render_source(t: Target, body: str, entry: str, *, textures=(), uniforms=(), outputs=(),
                  functions: str = "", header: str = "", stage: str | None = None,
                  extras=(), geometry=None) -> str:
    """Finished target source for a body already written in the dialect: the one path every
    technique, the parity suite and the semantics tests go through (prelude, [rename],
    entry wrapper for `stage` (default: the target's), literal suffixes).
    `uniforms` is a list of (name, parameter type); `extras` what extra_bodies gives (only
    an entry template that reads it uses it); `uniform_block` (bindings.uniform_block) is
    the std140 layout of the uniforms and sg_size, for a target declaring them as a block."""
    env, stage = _env(), stage or t.stage
    prelude = env.get_template(_rel(t.prelude_path)).render(stage=stage)
    marker = "\x00sg-prelude\x00"         # where the prelude goes, once the rest is known
    src = env.get_template(_rel(t.entry_path_for(stage))).render(
        header=header, prelude=marker, body=t.rename_calls(body.rstrip("\n")), entry=entry,
        functions=t.rename_calls(functions.strip("\n")), textures=list(textures),
        uniforms=[{"name": n, "decl_type": t.types[ty]} for n, ty in uniforms],
        outputs=list(outputs), extras=list(extras), geometry=dict(geometry or {}),
        uniform_block=uniform_block(t, [(n, glsl_type(ty)) for n, ty in uniforms] +
                                    [SIZE_UNIFORM]))
    if t.options.get("prune_prelude"):
        from .prune import prune
        prelude = prune(prelude, src.replace(marker, ""))
    src = src.replace(marker, prelude)
    return t.finish(src)


def render_geometry_fragment(v: Variant, form: str) -> str:
    """The fragment program of v's geometry pass (v's technique has stage "vert" and a
    [geometry] fragment body; docs/geometry.md) in one of its two forms:
    - "raster": what a host draws after the vertex program (GL targets' entry_raster.j2:
      the varyings come from the rasterizer);
    - "visibility": the full-screen form every backend's validation runs, reading the
      reference's visibility buffer and the vertex pass's outputs (geometry.visibility_*).
    The body is the same dialect in both, reading sg_in_<vertex output>."""
    from .geometry import visibility_prefix, visibility_textures
    t, tech = v.target, v.technique
    varyings = list(tech.outputs)
    try:
        frag = _env().get_template(_rel(tech.folder / tech.geometry["fragment"])).render(
            technique=tech, p=_Spelled(v), target=t.name, const_array=t.const_array,
            tables=tables_on_demand)
        geometry = {**tech.geometry, "varyings": varyings}
        common = dict(uniforms=[(uniform_name(u.name), u.type) for u in v.uniforms],
                      outputs=list(tech.geometry.get("targets", {})),
                      header=f"generated by shadergen {__version__}: {tech.name} ({form} "
                             f"fragment program, {t.language}); do not edit",
                      geometry=geometry)
        if form == "raster":
            return render_source(t, frag, v.entry, stage="raster", **common)
        return render_source(t, visibility_prefix(varyings) + frag, v.entry,
                             textures=visibility_textures(varyings), **common)
    except (jinja2.TemplateError, ValueError, KeyError) as e:
        raise fail(f"cannot generate {tech.name}'s {form} fragment program for target "
                   f"{t.name}: {e}", v.span, hint="this is a shadergen template bug; please "
                   "report it", exit_code=ExitCode.INTERNAL, code="E-render")
