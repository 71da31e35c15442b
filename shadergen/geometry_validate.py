"""Validation of a geometry pass (docs/geometry.md, "Validation"): per vertex, per pixel
through the reference's visibility buffer on every backend, and GL's own rasterization.

- Per vertex: the vertex program on every target that has a form of it (GL: transform
  feedback; OpenCL: the kernel over the vertex buffer) against the float64 reference at
  every vertex of the mesh.
- Per pixel: the reference rasterizes the mesh once (shadergen/geometry.py) into a
  visibility buffer; every backend's visibility form of the fragment program reads it and the
  reference's per-vertex outputs (rounded to float32, so the per-pixel stage is checked on
  its own) and is compared at every covered pixel with the reference's fragment program on
  the same samples. Vulkan, which has no vertex form, runs this form too.
- Raster: GL draws the mesh itself (vertex + fragment program, depth buffer); compared with
  the reference's pixels where both are covered, leaving out pixels within 1 px of a
  silhouette (geometry.silhouette); the check fails if more than 2 % of the covered pixels
  are left out. The tolerance adds to the technique's the reference's own change per pixel
  times the vertex snapping GL allows (GL_SUBPIXEL_BITS: a sample may land that far from
  where the float64 rasterizer put it).
"""
from __future__ import annotations

import dataclasses
import importlib
from dataclasses import dataclass, field

import numpy as np

from . import geometry
from .catalog import techniques
from .errors import fail
from .inputs import make_inputs, quantize
from .metrics import compare
from .plan import Variant, uniform_name
from .reference import REFERENCES
from .render import render_geometry_fragment, render_variant
from .runners import BackendUnavailable, CompileError, get_runner
from .runners.base import RunRequest
from .target import targets
from .validate import request_for

# The share of covered pixels the raster comparison may leave out at silhouettes (#11).
MAX_SILHOUETTE_SHARE = 0.02


@dataclass
class Row:
    stage: str          # "vertex" | "pixel" | "raster"
    backend: str
    output: str
    max_abs: float
    tolerance: float
    samples: int        # vertices or pixels compared
    note: str = ""
    # the raster rows' tolerance varies per pixel (tolerance + slack): whether every
    # compared pixel is within its own; None: max_abs <= tolerance decides
    passed: bool | None = None

    @property
    def ok(self) -> bool:
        if self.passed is not None:
            return self.passed
        return bool(np.isfinite(self.max_abs) and self.max_abs <= self.tolerance)


@dataclass
class GeometryReport:
    technique: str
    grid: tuple[int, int]
    size: tuple[int, int]
    rows: list[Row] = field(default_factory=list)
    skipped: dict[str, str] = field(default_factory=dict)     # backend -> why
    covered: int = 0
    left_out: int = 0                                        # silhouette pixels

    @property
    def silhouette_share(self) -> float:
        return self.left_out / max(self.covered, 1)

    @property
    def ok(self) -> bool:
        return (all(r.ok for r in self.rows) and bool(self.rows) and
                self.silhouette_share <= MAX_SILHOUETTE_SHARE)

    def to_json(self) -> dict:
        return {"pass": self.technique, "grid": list(self.grid), "size": list(self.size),
                "ok": self.ok, "covered": self.covered, "left_out": self.left_out,
                "silhouette_share": self.silhouette_share, "skipped": dict(self.skipped),
                "rows": [{"stage": r.stage, "backend": r.backend, "output": r.output,
                          "max_abs": r.max_abs if np.isfinite(r.max_abs) else None,
                          "tolerance": r.tolerance, "samples": r.samples, "ok": r.ok,
                          "note": r.note} for r in self.rows]}

    def table(self) -> str:
        head = f"{'stage':7} {'backend':8} {'output':9} {'max_abs':>9} {'tol':>9} {'n':>6}  ok"
        lines = [head] + [f"{r.stage:7} {r.backend:8} {r.output:9} {r.max_abs:9.3g} "
                          f"{r.tolerance:9.3g} {r.samples:6d}  {'ok' if r.ok else 'FAIL'}"
                          f"{'  ' + r.note if r.note else ''}" for r in self.rows]
        lines.append(f"silhouette: {self.left_out} of {self.covered} covered pixels left out "
                     f"({100 * self.silhouette_share:.2f} %, limit "
                     f"{100 * MAX_SILHOUETTE_SHARE:g} %)")
        lines += [f"skipped {b}: {why}" for b, why in sorted(self.skipped.items())]
        return "\n".join(lines)


def _variant(technique: str, target: str, params: dict) -> Variant:
    from .api import _variant as api_variant
    return api_variant(technique, target, params)


def shade_reference(technique: str, varyings: dict, params: dict) -> dict:
    """The reference's fragment program of a geometry technique (reference.py's `shade`)."""
    mod = importlib.import_module(f"shadergen.techniques.{technique}.reference")
    return mod.shade(varyings, params)


def validate_geometry(technique: str, params: dict | None = None, *,
                      grid: tuple[int, int] = (48, 32), size: tuple[int, int] = (512, 384),
                      view: geometry.View = geometry.View(), backends=None,
                      seed: int = 0, sources: dict | None = None,
                      variants: dict | None = None,
                      fragments: dict | None = None) -> GeometryReport:
    """Every check of the geometry pass of `technique` (stage "vert"). `sources` replaces
    a target's generated vertex program ({target: source}: a planted error, or a pack's
    file); `variants` ({target: Variant}) gives the programs' entry points and parameters
    (a pack's; default: the API's, from `params`); `fragments` ({target: source}) the raster
    fragment programs GL draws with (a pack's files)."""
    t = techniques()[technique]
    if t.stage != "vert" or "fragment" not in t.geometry:
        raise fail(f"{technique} is not a geometry technique (stage = \"vert\" with a "
                   f"[geometry] fragment program)")
    params = {n: p.default for n, p in t.params.items()} | dict(params or {})
    names = sorted(targets() if backends is None else backends)
    rep = GeometryReport(technique, tuple(grid), tuple(size))
    inputs = {n: quantize(a.astype(np.float64), t.inputs[n].format)
              for n, a in make_inputs(t.inputs, tuple(grid), seed).items()}
    ref = REFERENCES[technique](inputs, params)
    tol = t.tolerance.max_abs
    tris = geometry.MESHES[t.geometry["mesh"]](*grid)
    view_proj = view.model_view_proj(size)
    vis = geometry.rasterize(geometry.clip_positions(ref[t.geometry["position"]], view_proj),
                             tris, size)
    pixels = shade_reference(technique, {o: geometry.interpolate(vis, ref[o])
                                         for o in t.outputs}, params)
    cov = vis.covered
    sil = geometry.silhouette(vis, tris)
    rep.covered, rep.left_out = int(cov.sum()), int((sil & cov).sum())
    ref32 = {o: ref[o].astype(np.float32) for o in t.outputs}
    for name in names:
        tg = targets()[name]
        if not (tg.emits(technique) or tg.stage == "frag" or tg.stage == "kernel"):
            rep.skipped[name] = f"target {name} has no geometry pass (stage {tg.stage})"
            continue
        try:
            _one_backend(rep, t, name, params, inputs, ref, ref32, vis, pixels, tris,
                         view_proj, sil, tol, (sources or {}).get(name), variants or {},
                         (fragments or {}).get(name))
        except BackendUnavailable as e:
            rep.skipped[name] = str(e)
    return rep


def _one_backend(rep, t, name, params, inputs, ref, ref32, vis, pixels, tris, view_proj,
                 sil, tol, planted, variants, fragment):
    tg = targets()[name]
    runner = get_runner(tg.runner)
    has_vertex = tg.emits(t.name)
    v = variants.get(name)
    if v is None:
        some = next(iter(variants.values()), None) or _variant(t.name, "glsl", params)
        # a target without the vertex form (Vulkan) runs the visibility form alone: the
        # same parameters, this target's spelling
        v = (_variant(t.name, name, params) if has_vertex and not variants else
             dataclasses.replace(some, target=tg))
    uniforms = {uniform_name(p.name): (p.type, p.value) for p in v.uniforms}
    if has_vertex:
        src = planted or render_variant(v)
        out = runner.run(request_for(v, src, inputs, rep.grid))
        for o in t.outputs:
            m = compare(out[o], ref[o], tol)
            rep.rows.append(Row("vertex", name, o, m.max_abs if not m.nonfinite else np.inf,
                                tol, rep.grid[0] * rep.grid[1]))
    else:
        rep.rows.append(Row("vertex", name, "-", 0.0, tol, 0,
                            f"no vertex form on {name} (docs/geometry.md)"))
    cov = vis.covered
    # per pixel: the visibility form on the reference's samples
    vsrc = render_geometry_fragment(v, "visibility")
    tex = {**vis.textures(), **{f"sg_vtx_{o}": ref32[o] for o in t.outputs}}
    req = RunRequest(vsrc, v.entry, rep.size, tex, filters={k: "nearest" for k in tex},
                     uniforms=uniforms, outputs=list(t.geometry["targets"]),
                     options=list(tg.options.get("build_options", [])))
    from . import binaries
    if binaries.declared(tg):                  # Vulkan runs the SPIR-V, as a host does
        req.binary = binaries.compile_source(tg, vsrc, tg.stage, v.entry)
    got = runner.run(req)
    for o in t.geometry["targets"]:
        m = compare(got[o][cov], pixels[o][cov], tol)
        rep.rows.append(Row("pixel", name, o, m.max_abs if not m.nonfinite else np.inf,
                            tol, int(cov.sum())))
    # GL's own rasterization of the mesh
    if has_vertex and hasattr(runner, "draw_mesh"):
        vsrc = planted or render_variant(v)
        fsrc = fragment or render_geometry_fragment(v, "raster")
        drawn = runner.draw_mesh(vsrc, fsrc, inputs, tris, uniforms, view_proj,
                                 list(t.geometry["targets"]), rep.size, t.geometry)
        bits = runner.subpixel_bits() if hasattr(runner, "subpixel_bits") else 4
        rep.rows += raster_rows(name, drawn, pixels, vis, tris, sil, tol, bits,
                                list(t.geometry["targets"]))


def raster_rows(backend: str, drawn: dict, pixels: dict, vis, tris, sil, tol: float,
                bits: int, outputs: list[str]) -> list[Row]:
    """GL's raster (`drawn`, target -> (H, W, 4)) against the reference's pixels where both
    cover, silhouette pixels left out; per pixel the tolerance is `tol` plus the reference's
    change per pixel times 2^-bits (the window snapping GL_SUBPIXEL_BITS allows)."""
    keep = vis.covered & ~sil
    rows = []
    for o in outputs:
        slack = _change_per_pixel(pixels[o], vis, tris)[keep] * 2.0 ** -bits
        diff = np.abs(np.asarray(drawn[o], np.float64) - pixels[o])[keep].max(-1)
        diff = np.where(np.isfinite(diff), diff, np.inf)
        k = int(np.argmax(diff)) if diff.size else 0
        ratio = float(np.max(diff / (tol + slack))) if diff.size else 0.0
        rows.append(Row(
            "raster", backend, o, float(diff[k]) if diff.size else 0.0,
            tol + (float(slack[k]) if diff.size else 0.0), int(keep.sum()),
            f"per-pixel tolerance {tol:g} + change/px x 2^-{bits} (shown at the largest "
            f"error); worst error/tolerance {ratio:.2f}", passed=ratio <= 1.0))
    return rows


def _change_per_pixel(img: np.ndarray, vis: geometry.Visibility, tris) -> np.ndarray:
    """Per pixel, the largest change of any channel to a 4-neighbour drawn with the same or
    a near triangle (geometry.near): how much the value moves per pixel of sample
    displacement (the silhouette pixels, left out anyway, get 0)."""
    h, w = vis.tri.shape
    out = np.zeros((h, w))
    for dy, dx in ((0, 1), (0, -1), (1, 0), (-1, 0)):
        ys = slice(max(dy, 0), h + min(dy, 0))
        yd = slice(max(-dy, 0), h + min(-dy, 0))
        xs = slice(max(dx, 0), w + min(dx, 0))
        xd = slice(max(-dx, 0), w + min(-dx, 0))
        both = (vis.tri[yd, xd] >= 0) & (vis.tri[ys, xs] >= 0)
        same = np.zeros_like(both)
        same[both] = geometry.near(vis.vertices[yd, xd][both], vis.vertices[ys, xs][both],
                                   tris)
        d = np.abs(img[ys, xs] - img[yd, xd]).max(-1)
        out[yd, xd] = np.maximum(out[yd, xd], np.where(same, d, 0.0))
    return out


def validate_pack_geometry(pack, only=None, seed: int = 0,
                           planned: list[str] | None = None) -> list[GeometryReport]:
    """validate_geometry for every geometry pass of a pack (its vertex and fragment programs
    as the pack holds them; the visibility forms generated, also on the `planned` targets --
    default: the pack's -- that have no vertex form), one report per pass."""
    passes: dict[tuple[str, str], list] = {}
    for e in pack.entries:
        if e.variant.stage == "vert":
            passes.setdefault((e.variant.material, e.variant.slot), []).append(e)
    out = []
    for (material, slot), entries in sorted(passes.items()):
        v = entries[0].variant
        names = sorted({e.variant.target.name for e in entries} |
                       {t for t in (planned or pack_targets(pack))
                        if not targets()[t].emits(v.technique.name)
                        and targets()[t].stage in ("frag", "kernel")})
        if only:
            names = [n for n in names if n in only]
        rep = validate_geometry(v.technique.name, {k: p.value for k, p in v.params.items()},
                                backends=names, seed=seed,
                                sources={e.variant.target.name: e.source for e in entries},
                                variants={e.variant.target.name: e.variant for e in entries},
                                fragments={e.variant.target.name: e.fragment_source
                                           for e in entries if e.fragment_source})
        rep.technique = f"{material}.{slot} ({v.technique.name})"
        out.append(rep)
    return out


def pack_targets(pack) -> list[str]:
    return sorted({e.variant.target.name for e in pack.entries})
