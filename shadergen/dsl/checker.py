"""Check parsed modules against the technique declarations and resolve them into IR.

``check_file``/``check_source`` load the file and everything it imports, then check every
module; all errors of all files are raised together (exit code 2), warnings ride on the
returned Program. Error codes are listed in docs/dsl.md ("Error catalogue").
"""
from __future__ import annotations

import difflib
import functools
import os
from dataclasses import dataclass, replace
from pathlib import Path

from .. import costs, ir
from ..catalog import Param, Technique, techniques
from ..errors import Diagnostic, ExitCode, ShadergenError, Span, fail
from ..safe_io import NotRegular, TooLarge, read_regular
from ..target import targets
from . import ast, camera_setting
from .parsecache import parse_cached
from .parser import MAX_SOURCE_BYTES, MAX_TOKENS, count_tokens
from .reserved import name_problem
from .types import Converter, Type, example, parse_type

MAX_IMPORTED_FILES = 256
MAX_TOTAL_BYTES = 16 * 1024 * 1024
MAX_TOTAL_TOKENS = 2 * MAX_TOKENS    # a program with its imports: its parse stays ~3 s
MAX_DIAGNOSTICS = 200
MAX_HINTS = 64                 # "did you mean" suggestions per run
MAX_RESOLUTION = 8192

SCENE_SETTINGS = {
    # name: (type, range, default, doc) -- docs/dsl.md "Scene settings" lists the same
    "resolution": ("resolution", (1, MAX_RESOLUTION), ir.DEFAULT_RESOLUTION,
                   "image size hint (width, height) in pixels"),
    "precision": ("enum(high, medium, fast)", None, "high",
                  "high: float32, degenerate input guarded; medium: float16 storage of inputs "
                  "and outputs; fast: relaxed math, guards off (docs/precision.md)"),
    "error_budget": ("float", (1e-9, 1.0), None,
                     "largest absolute error the scene accepts per output channel"),
    "cost_table": (f"enum({', '.join(costs.names())})", None, costs.DEFAULT_CLASS,
                   "the committed cost table `auto` knobs are resolved with (shadergen/costs)"),
    "camera": ("camera", None, None,
               "`{eye: (x, y, z), look_at: (x, y, z)}`, optionally `up`, `roll`, `fov` (45deg), "
               "`near`, `far`: every technique that reads the camera gets it (docs/camera.md)"),
}


def did_you_mean(name: str, options) -> str | None:
    close = difflib.get_close_matches(str(name), [str(o) for o in options], n=1, cutoff=0.6)
    return f"did you mean '{close[0]}'?" if close else None


@functools.lru_cache(maxsize=512)
def _type(text: str) -> Type:
    return parse_type(text)


def known_models(cat: dict[str, Technique]) -> list[str]:
    """The talk's material kinds plus any model a technique declares."""
    return sorted(set(ir.MODELS) | {m for t in cat.values() for m in t.models})


def _clip(s: str, n: int = 80) -> str:
    return s if len(s) <= n else s[:n] + "..."


def _where(span: Span | None) -> str:
    return f"{span.file}:{span.line}:{span.col}" if span else "?"


@dataclass
class _Decl:
    """A material's `uniform`/`const` declaration while its material is checked."""

    decl: ast.Decl
    type: Type | None          # None: const without a type (converted where used)
    bad: bool = False          # its own error is reported: feeding it reports nothing more
    used: bool = False


class _Checker:
    def __init__(self, cat: dict[str, Technique]):
        self.cat = cat
        self.diags: list[Diagnostic] = []
        # A file that did not load or parse completely: a material or scene may be missing
        # because of an error already reported, so its absence is not reported again.
        self.incomplete = False
        self.hints_left = MAX_HINTS

    def suggest(self, name: str, options) -> str | None:
        """did_you_mean, for the first MAX_HINTS problems only: each compares the name with
        every option, and a file of a thousand typos needs no thousand suggestions."""
        self.hints_left -= 1
        return did_you_mean(name, options) if self.hints_left >= 0 else None

    def error(self, msg, span, hint=None, *, code: str):
        self.diags.append(Diagnostic(msg, span, hint=hint, code=code))

    def warn(self, msg, span, code, hint=None):
        self.diags.append(Diagnostic(msg, span, severity="warning", hint=hint, code=code))

    def name(self, name: str, span: Span | None, what: str) -> None:
        bad = name_problem(name)
        if bad:
            self.error(f"{what} name: {bad[0]}", span, hint=bad[1], code="E-identifier")

    # -- a technique parameter ------------------------------------------------------------
    def ptype(self, p: Param, tech: str, span) -> Type | None:
        try:
            return _type(str(p.type))
        except ValueError as e:
            self.error(f"technique '{tech}' declares parameter '{p.name}' with {e}", span,
                       hint="fix its technique.toml", code="E-declaration")
            return None

    def param(self, p: Param, t: Type, v: ast.Value, tech: str, decls: dict,
              span) -> ir.ParamValue | None:
        what = f"parameter '{p.name}' of {tech}"
        conv = Converter(self.error, what, p.range, p.unit, self.suggest)
        if v.kind == "ident" and v.value in decls and not (
                t.kind == "enum" and v.value in t.values) and v.value not in ("true", "false"):
            return self.bind(p, t, decls[v.value], tech, v.span)
        if v.kind == "auto":
            return self.auto(p, v, tech, conv)
        if v.kind == "uniform":
            if not p.uniform or not t.uniformable:
                self.error(f"{what} cannot be a uniform", v.span,
                           hint="it changes the generated code; give it a constant value",
                           code="E-not-uniform")
                return None
            if v.value is None:
                return ir.ParamValue(p.name, p.type, p.default, True, v.span)
            value = conv(v.value, t)
            return None if value is None else ir.ParamValue(p.name, p.type, value, True, v.span)
        if v.kind == "ident" and t.kind != "enum" and v.value not in ("true", "false"):
            self.error(f"{what}: unknown name '{v.value}'", v.span,
                       hint=self.suggest(v.value, decls) or
                       (f"declare it: `uniform {v.value} : {t}` or `const {v.value} = ...`"
                        if t.uniformable else None), code="E-unknown-name")
            return None
        value = conv(v, t)
        return None if value is None else ir.ParamValue(p.name, p.type, value, False, span)

    def auto(self, p: Param, v: ast.Value, tech: str, conv) -> ir.ParamValue | None:
        """`auto` / `auto(budget)`: a declared quality knob the plan sets (quality.py)."""
        q = self.cat[tech].quality.get(p.name)
        if q is None:
            knobs = ", ".join(self.cat[tech].quality)
            self.error(f"parameter '{p.name}' of {tech} is not a quality knob: it cannot be "
                       f"auto", v.span, hint=f"its knobs: {knobs}" if knobs else
                       f"{tech} declares no [quality.*] knob", code="E-auto")
            return None
        if q.content:
            self.error(f"parameter '{p.name}' of {tech} is content, not a cost knob: it cannot "
                       f"be auto (each setting is another result, none approximates another)",
                       v.span, hint=f"write the {p.name} you want, e.g. {p.name}: {q.truth}",
                       code="E-auto")
            return None
        budget = None
        if v.value is not None:
            budget = Converter(self.error, f"the error budget of auto '{p.name}'",
                               (1e-9, 1.0), "", self.suggest)(v.value, _type("float"))
            if budget is None:
                return None
        return ir.ParamValue(p.name, p.type, q.truth, False, v.span,
                             auto=ir.Auto(budget, v.span))

    def bind(self, p: Param, t: Type, entry: _Decl, tech: str, span) -> ir.ParamValue | None:
        """A parameter fed by a material's `uniform`/`const` declaration."""
        d, dtype = entry.decl, entry.type
        entry.used = True
        if entry.bad:
            return None
        what = f"{d.kind} '{d.name}' (for parameter '{p.name}' of {tech})"
        if d.kind == "uniform" and not (p.uniform and t.uniformable):
            self.error(f"parameter '{p.name}' of {tech} cannot be a uniform", span or d.span,
                       hint=f"it is fed by `uniform {d.name}` declared at {_where(d.span)}; "
                       "make it a const", code="E-not-uniform")
            return None
        if dtype is not None and str(dtype) != str(t):
            self.error(f"{d.kind} '{d.name}' is a {dtype} but parameter '{p.name}' of {tech} "
                       f"is a {t}", span or d.span, hint=f"declared at {_where(d.span)}",
                       code="E-type")
            return None
        if d.value is None:
            value = p.default
        else:
            value = Converter(self.error, what, p.range, p.unit, self.suggest)(d.value, t)
            if value is None:
                return None
        return ir.ParamValue(p.name, p.type, value, d.kind == "uniform", span or d.span,
                             binding=d.name)

    # -- declarations ---------------------------------------------------------------------
    def decls(self, m: ast.MaterialDecl) -> dict[str, _Decl]:
        out: dict[str, _Decl] = {}
        for d in m.decls:
            self.name(d.name, d.span, d.kind)
            if d.name in out:
                self.error(f"'{d.name}' is declared twice in material '{m.name}'", d.span,
                           hint=f"first declared at {_where(out[d.name].decl.span)}",
                           code="E-duplicate")
                continue
            dtype = None
            if d.type is not None:
                try:
                    dtype = _type(d.type)
                except ValueError:
                    dtype = None
                if dtype is None or not dtype.uniformable:
                    self.error(f"unknown type '{d.type}' for {d.kind} '{d.name}'", d.type_span,
                               hint=self.suggest(d.type, ["float", "int", "bool", "vec2",
                                                          "vec3", "vec4", "color"]) or
                               "types: float, int, bool, vec2, vec3, vec4, color",
                               code="E-unknown-type")
                    out[d.name] = _Decl(d, None, bad=True)
                    continue
                if d.value is not None and Converter(
                        self.error, f"{d.kind} '{d.name}'", unit=None, suggest=self.suggest)(
                        d.value, dtype) is None:
                    out[d.name] = _Decl(d, dtype, bad=True)
                    continue
            out[d.name] = _Decl(d, dtype)
        return out

    def material(self, m: ast.MaterialDecl) -> ir.Material:
        self.name(m.name, m.span, "material")
        models = known_models(self.cat)
        if m.model not in models:
            self.error(f"unknown material model '{m.model}'", m.model_span,
                       hint=self.suggest(m.model, models) or "models: " + ", ".join(models),
                       code="E-unknown-model")
        decls = self.decls(m)
        uses, slots = [], {}
        for a in m.assigns:
            if a.slot in slots:
                self.error(f"slot '{a.slot}' of material '{m.name}' is assigned twice", a.span,
                           hint=f"first assigned at {_where(slots[a.slot].span)}",
                           code="E-duplicate")
                continue
            slots[a.slot] = a
            t = self.cat.get(a.technique)
            if t is None:
                self.error(f"unknown technique '{a.technique}'", a.technique_span,
                           hint=self.suggest(a.technique, self.cat) or "see `shadergen list`",
                           code="E-unknown-technique")
                continue
            if a.slot != t.slot:
                self.error(f"technique '{t.name}' fills slot '{t.slot}', not '{a.slot}'",
                           a.span, hint=f"write `{t.slot} = {t.name}(...)`", code="E-slot")
            if m.model in models and m.model not in t.models:
                self.error(f"technique '{t.name}' is not available for model '{m.model}'",
                           a.technique_span, hint="models it supports: " + ", ".join(t.models),
                           code="E-model")
            uses.append(self.use(a, t, decls))
        for name, e in decls.items():
            d = e.decl
            if not e.used and not e.bad:
                self.warn(f"{d.kind} '{name}' of material '{m.name}' feeds no parameter",
                          d.span, code="W-unused-decl",
                          hint="a declaration feeds the parameters of the same name, or those "
                          "that name it as their value")
        return ir.Material(m.name, m.model, uses, m.span,
                           uniforms={n: e.type and str(e.type) for n, e in decls.items()
                                     if e.decl.kind == "uniform"})

    def use(self, a: ast.Assign, t: Technique, decls: dict) -> ir.TechniqueUse:
        params: dict[str, ir.ParamValue] = {}
        given: dict[str, ast.Arg] = {}
        for arg in a.args:
            p = t.params.get(arg.name)
            if p is None:
                self.error(f"technique '{t.name}' has no parameter '{arg.name}'", arg.span,
                           hint=self.suggest(arg.name, t.params) or
                           "parameters: " + ", ".join(t.params), code="E-unknown-param")
            elif arg.name in given:
                self.error(f"parameter '{arg.name}' given twice", arg.span,
                           hint=f"first given at {_where(given[arg.name].span)}",
                           code="E-duplicate")
            else:
                given[arg.name] = arg
                pt = self.ptype(p, t.name, arg.span)
                pv = pt and self.param(p, pt, arg.value, t.name, decls, arg.span)
                if pv:
                    params[arg.name] = pv
        missing = []
        for p in t.params.values():
            if p.name in given:
                continue
            if p.name in decls:
                pt = self.ptype(p, t.name, a.span)
                pv = pt and self.bind(p, pt, decls[p.name], t.name, None)
                if pv:
                    params[p.name] = pv
            elif p.default is None:
                missing.append(p)
            else:
                params[p.name] = ir.ParamValue(p.name, p.type, p.default)
        values = {n: pv.value for n, pv in params.items() if not pv.uniform}
        for n, pv in params.items():
            why = t.params[n].count_problem(pv.value, values)
            if why:
                self.error(f"parameter '{n}' of {t.name}: {why}",
                           given[n].span if n in given else a.span, code="E-length")
        if missing:
            self.error(f"{t.name} needs argument(s) {', '.join(p.name for p in missing)}",
                       a.technique_span, hint="e.g. " + ", ".join(
                           f"{p.name}: {_example(p)}" for p in missing),
                       code="E-missing-arg")
        return ir.TechniqueUse(a.slot, t.name, params, a.span)

    # -- scenes ---------------------------------------------------------------------------
    def scene(self, s: ast.SceneDecl, materials: dict[str, ir.Material]) -> ir.Scene:
        self.name(s.name, s.span, "scene")
        used: dict[str, ir.Material] = {}
        for name, span in s.uses:
            if name not in materials and self.incomplete:
                continue
            if name not in materials:
                self.error(f"scene '{s.name}' uses unknown material '{name}'", span,
                           hint=self.suggest(name, materials), code="E-unknown-material")
            elif name in used:
                self.error(f"material '{name}' is used twice", span, code="E-duplicate")
            else:
                used[name] = materials[name]
        tnames: list[str] = []
        for name, span in s.targets:
            if name not in targets():
                self.error(f"unknown target '{name}'", span,
                           hint=self.suggest(name, targets()) or
                           "targets: " + ", ".join(targets()), code="E-unknown-target")
            elif name in tnames:
                self.warn(f"target '{name}' is listed twice", span, code="W-duplicate")
            else:
                tnames.append(name)
        resolution = ir.DEFAULT_RESOLUTION
        settings: dict = {"precision": SCENE_SETTINGS["precision"][2]}
        seen: dict[str, ast.Arg] = {}
        for st in s.settings:
            if st.name not in SCENE_SETTINGS:
                self.error(f"unknown scene setting '{st.name}'", st.span,
                           hint=self.suggest(st.name, SCENE_SETTINGS) or
                           "settings: " + ", ".join(SCENE_SETTINGS), code="E-unknown-setting")
                continue
            if st.name in seen:
                self.error(f"scene setting '{st.name}' given twice", st.span,
                           hint=f"first given at {_where(seen[st.name].span)}",
                           code="E-duplicate")
                continue
            seen[st.name] = st
            typ, rng, _, _ = SCENE_SETTINGS[st.name]
            if typ == "resolution":
                r = self.resolution(st.value)
                resolution = r or resolution
                continue
            if typ == "camera":
                cam = camera_setting.check(st.value, self.error, self.suggest)
                if cam is not None:
                    settings["camera"] = cam
                continue
            v = Converter(self.error, f"scene setting '{st.name}'", rng,
                          suggest=self.suggest)(st.value, _type(typ))
            if v is not None:
                settings[st.name] = v
        if not used:
            self.warn(f"scene '{s.name}' uses no material", s.span, code="W-empty-scene",
                      hint="add `use <material>`")
        mats = list(used.values())
        if "camera" in settings:
            mats = camera_setting.apply(settings["camera"], seen["camera"].span, mats,
                                        resolution, self.error)
        return ir.Scene(s.name, s.span.file if s.span else "", mats,
                        tnames or sorted(targets()), resolution, settings, s.span,
                        self.frame_outputs(s, used))

    def frame_outputs(self, s: ast.SceneDecl, used: dict[str, ir.Material]) -> list:
        """`output NAME = material.slot.output`: each part names what the scene has."""
        out: list[ir.FrameOutput] = []
        for name, mat, slot, output in s.outputs:
            self.name(name.name, name.span, "frame output")
            if any(o.name == name.name for o in out):
                self.error(f"frame output '{name.name}' is declared twice", name.span,
                           code="E-duplicate")
                continue
            m = used.get(mat.name)
            if m is None:
                if not self.incomplete:
                    self.error(f"frame output '{name.name}' reads material '{mat.name}', which "
                               f"scene '{s.name}' does not use", mat.span,
                               hint=self.suggest(mat.name, used) or
                               f"add `use {mat.name}`, or name one of: {', '.join(used)}",
                               code="E-unknown-material")
                continue
            use = next((u for u in m.uses if u.slot == slot.name), None)
            if use is None:
                self.error(f"material '{m.name}' has no slot '{slot.name}'", slot.span,
                           hint="its slots: " + ", ".join(u.slot for u in m.uses),
                           code="E-unknown-slot")
                continue
            outputs = techniques()[use.technique].outputs
            if output.name not in outputs:
                self.error(f"{use.technique} (slot '{slot.name}' of '{m.name}') has no output "
                           f"'{output.name}'", output.span,
                           hint="its outputs: " + ", ".join(outputs), code="E-unknown-output")
                continue
            out.append(ir.FrameOutput(name.name, m.name, slot.name, output.name, name.span))
        return out

    def resolution(self, v: ast.Value) -> tuple[int, int] | None:
        comps = v.value if v.kind == "tuple" else []
        if len(comps) != 2 or any(c.kind != "number" or c.unit not in ("", "px") or
                                  not float(c.value).is_integer() or
                                  not 1 <= c.value <= MAX_RESOLUTION for c in comps):
            self.error(f"resolution is a pair of integers in [1, {MAX_RESOLUTION}] (pixels)",
                       v.span, hint="e.g. resolution = (128, 128)", code="E-type")
            return None
        return int(comps[0].value), int(comps[1].value)


def _example(p: Param) -> str:
    try:
        return example(_type(str(p.type)))
    except ValueError:
        return "..."


class _Loader:
    """Read the root file and, depth first, everything it imports (each file once)."""

    def __init__(self, root_file: str, allow_outside: bool):
        self.root_dir = Path(root_file).resolve().parent
        self.allow_outside = allow_outside
        self.modules: list[ast.Module] = []
        self.sources: dict[str, str] = {}
        self.loaded: set[Path] = set()
        self.diags: list[Diagnostic] = []
        self.total = 0
        self.tokens = 0

    def load(self, text: str, file: str, chain: tuple[Path, ...],
             tokens: int | None = None) -> None:
        self.sources[file] = text
        self.total += len(text)
        self.tokens += count_tokens(text, MAX_TOKENS) if tokens is None else tokens
        try:
            mod, syntax = parse_cached(text, file)
        except ShadergenError as e:          # refused before parsing (size, NUL, depth)
            self.diags.extend(e.diagnostics)
            return
        self.diags.extend(syntax)
        if mod is None:
            return
        for imp in mod.imports:
            self.follow(imp, file, chain)
        self.modules.append(mod)          # after its imports: declarations in dependency order

    def follow(self, imp: ast.Import, importer: str, chain: tuple[Path, ...]) -> None:
        try:
            self._follow(imp, importer, chain)
        except OSError as e:       # e.g. a name too long for the file system
            self.diags.append(Diagnostic(f"cannot import \"{_clip(imp.path)}\": {e.strerror}",
                                         imp.span, code="E-import"))

    def _follow(self, imp: ast.Import, importer: str, chain: tuple[Path, ...]) -> None:
        def err(msg, hint=None, code="E-import"):
            self.diags.append(Diagnostic(msg, imp.span, hint=hint, code=code))
        if not imp.path or any(ord(c) < 32 or c == "\x7f" for c in imp.path):
            return err("import path is empty or contains a control character")
        if imp.path.rsplit("/", 1)[-1] in ("", ".", ".."):   # "lib.sg/" would resolve as a file
            return err(f"import \"{_clip(imp.path)}\" names a folder, not a file",
                       hint="an import names a .sg file, e.g. import \"lib/skin.sg\"")
        shown = os.path.normpath(os.path.join(os.path.dirname(importer), imp.path))
        try:
            resolved = (Path(importer).resolve().parent / imp.path).resolve()
        except (OSError, RuntimeError, ValueError) as e:
            return err(f"cannot resolve import \"{_clip(imp.path)}\": {e}")
        if resolved in chain:
            names = [p.name for p in chain[chain.index(resolved):]] + [resolved.name]
            return err("import cycle: " + " -> ".join(names),
                       hint="a file may not import itself, directly or through others",
                       code="E-import-cycle")
        if not self.allow_outside and not resolved.is_relative_to(self.root_dir):
            return err(f"import \"{_clip(imp.path)}\" is outside the scene's folder",
                       hint="imports stay under the folder of the file being checked; pass "
                       "--allow-outside-imports to allow this one", code="E-import-outside")
        if resolved in self.loaded:
            return
        if resolved.exists() and not resolved.is_file():
            return err(f"import \"{_clip(imp.path)}\" is not a regular file",
                       code="E-import-missing")
        if not resolved.is_file():
            siblings = sorted(p.name for p in resolved.parent.glob("*.sg")) \
                if resolved.parent.is_dir() else []
            return err(f"imported file \"{_clip(imp.path)}\" does not exist",
                       hint=did_you_mean(resolved.name, siblings), code="E-import-missing")
        if len(self.loaded) >= MAX_IMPORTED_FILES:
            return err(f"more than {MAX_IMPORTED_FILES} imported files", code="E-too-large")
        self.loaded.add(resolved)
        try:
            text = read_source(resolved, shown)
        except ShadergenError as e:        # located at the import where the file gives none
            self.diags.extend(replace(d, span=d.span or imp.span) for d in e.diagnostics)
            return
        if self.total + len(text) > MAX_TOTAL_BYTES:
            return err(f"the program with its imports exceeds {MAX_TOTAL_BYTES} bytes",
                       code="E-too-large")
        left = MAX_TOTAL_TOKENS - self.tokens
        tokens = count_tokens(text, min(left, MAX_TOKENS))   # one count for both limits
        if tokens > MAX_TOKENS:
            return err(f"imported file has more than {MAX_TOKENS} tokens, the limit for one "
                       f"file", hint="split it into files joined with `import`",
                       code="E-too-large")
        if tokens > left:
            return err(f"the program with its imports exceeds {MAX_TOTAL_TOKENS} tokens",
                       hint="the limit keeps a check within seconds (docs/dsl.md, Limits)",
                       code="E-too-large")
        self.load(text, shown, chain + (resolved,), tokens)


def check_source(text: str, file: str, *, allow_outside_imports: bool = False,
                 catalog: dict[str, Technique] | None = None) -> ir.Program:
    """Parse, load imports, check; raise ShadergenError with every error found, else IR.

    ``file`` names the text in diagnostics and is where imports are resolved from.
    ``catalog`` replaces the technique declarations (tests use made-up techniques).
    """
    loader = _Loader(file, allow_outside_imports)
    root = Path(file).resolve()
    loader.loaded.add(root)
    loader.load(text, file, (root,))
    c = _Checker(techniques() if catalog is None else catalog)
    c.diags.extend(loader.diags)
    materials: dict[str, ir.Material] = {}
    folded: dict[str, str] = {}                  # casefolded name -> the name declared
    c.incomplete = bool(loader.diags)
    root_mod = loader.modules[-1] if loader.modules and loader.modules[-1].file == file else None
    for mod in loader.modules:
        for m in mod.materials:
            if m.name in materials:
                c.error(f"material '{m.name}' is declared twice", m.span,
                        hint=f"first declared at {_where(materials[m.name].span)}",
                        code="E-duplicate")
                continue
            twin = folded.setdefault(m.name.casefold(), m.name)
            if twin != m.name:      # one pack folder on macOS and Windows file systems
                c.error(f"material '{m.name}' differs from material '{twin}' only in case",
                        m.span, hint=f"'{twin}' is declared at "
                        f"{_where(materials[twin].span)}; their pack folders would be one "
                        f"folder on a case-insensitive file system: rename one",
                        code="E-duplicate")
                continue
            materials[m.name] = c.material(m)
            materials[m.name].file = mod.file
    scenes: list[ir.Scene] = []
    if root_mod is not None:
        for s in root_mod.scenes:
            if any(x.name == s.name for x in scenes):
                c.error(f"scene '{s.name}' is declared twice", s.span, code="E-duplicate")
                continue
            scenes.append(c.scene(s, materials))
        if not scenes and not c.incomplete:
            c.error("no scene declared", Span(file, 1, 1),
                    hint="add e.g. `scene demo { use <material> targets glsl, opencl }`",
                    code="E-no-scene")
        used = {m.name for s in scenes for m in s.materials}
        for m in root_mod.materials if not c.incomplete else []:
            if m.name not in used and materials.get(m.name) is not None:
                c.warn(f"material '{m.name}' is not used by any scene", m.span,
                       code="W-unused-material", hint="add it to a scene's `use`, or delete it")
    order = {f: k for k, f in enumerate(loader.sources)}
    errors = [d for d in c.diags if d.severity == "error"]
    diags = _shown(c.diags, errors, order)
    if errors:
        raise ShadergenError(diags, ExitCode.BAD_INPUT, loader.sources)
    return ir.Program(file, scenes, warnings=diags, sources=loader.sources,
                      imports=[m.file for m in loader.modules[:-1]])


def _shown(diags: list[Diagnostic], errors: list[Diagnostic], order: dict) -> list[Diagnostic]:
    """At most MAX_DIAGNOSTICS, errors before warnings, in file and position order."""
    if len(diags) > MAX_DIAGNOSTICS:
        keep = errors[:MAX_DIAGNOSTICS]
        keep += [d for d in diags if d.severity != "error"][:MAX_DIAGNOSTICS - len(keep)]
        more = Diagnostic(f"{len(diags) - len(keep)} more diagnostic(s) not shown",
                          severity="note")
    else:
        keep, more = diags, None
    keep = sorted(keep, key=lambda d: (order.get(d.span.file, len(order)), d.span.line,
                                       d.span.col) if d.span else (len(order) + 1, 0, 0))
    return keep + ([more] if more else [])


def read_source(path: str | Path, shown: str | None = None) -> str:
    """The text of a .sg file; refuses unreadable, oversized, binary and non-UTF-8 files."""
    p, name = Path(path), shown or str(path)
    try:
        data = read_regular(p, MAX_SOURCE_BYTES)
    except TooLarge:
        raise fail(f"{name} is over {MAX_SOURCE_BYTES} bytes, the limit for one file",
                   Span(name, 1, 1), hint="split it into files joined with `import`",
                   code="E-too-large")
    except NotRegular as e:
        raise fail(f"cannot read {name}: it {e.strerror}", hint="give a .sg file",
                   code="E-io")
    except OSError as e:
        raise fail(f"cannot read {name}: {e.strerror}", code="E-io")
    if b"\0" in data:
        line = data[:data.index(b"\0")].count(b"\n") + 1
        raise fail("file contains a NUL byte", Span(name, line, 1),
                   hint="is this a binary file?", code="E-encoding")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data[:e.start].count(b"\n") + 1
        col = e.start - (data.rfind(b"\n", 0, e.start) + 1) + 1
        raise fail(f"file is not valid UTF-8 (byte 0x{data[e.start]:02x})",
                   Span(name, line, col), hint="save it as UTF-8", code="E-encoding")


def check_file(path: str | Path, *, allow_outside_imports: bool = False,
               catalog: dict[str, Technique] | None = None) -> ir.Program:
    return check_source(read_source(path), str(path),
                        allow_outside_imports=allow_outside_imports, catalog=catalog)
