#!/usr/bin/env python3
"""Render a shadergen pack's frame knowing only the pack: manifest.json and the sources.

    python examples/host/render.py PACK_DIR --out IMG_DIR [--target glsl|glsl_es|opencl]
        [--size WxH] [--externals FILE.npz] [--dump-externals FILE.npz] [--raw]
        [--dump-resources FILE.npz] [--exact-filtering] [--repeat N] [--passes]
        [--sheet FILE.png]

Imports numpy, moderngl (GL targets), pyopencl (opencl) and the standard library, nothing
of shadergen: it is what an engine integrating a pack has to do, written out.

The frame (manifest `frame`): the passes run in the manifest's order, each at frame size x
its `scale` (max(1, round(w * scale)), as shadergen rounds), or at its `size` [w, h] where
the manifest gives one (a fixed-size pass: the Navier-Stokes grid). Every resource is sized
the same way from its own `scale` or `size` and fed to the passes that read it (`reads`:
input -> resource).

Storage. Each pass writes float32 (GL: RGBA32F colour attachments read back; OpenCL: the
interface's float4 buffers). The host then quantizes the values to the resource's declared
format exactly as shadergen's inputs.quantize() does (unorm8: round-half-even of
clamp(x, 0, 1) * 255 in float32; float16: IEEE round to nearest even) and keeps the resource
as a texture / image *of that format* (GL dtype 'f1' / 'f2' / 'f4'; OpenCL UNORM_INT8 /
HALF_FLOAT / FLOAT). Why on the host and not by rendering into an RGBA8 / RGBA16F target:
GL leaves the float -> unorm rounding and float -> half rounding to the implementation, so
the stored values would depend on the driver; quantized here they are the same bits as the
ones shadergen's chained validation stores, and any difference is the programs'. (An engine
renders straight into the format; the cost here is one readback per pass.)

Binding (each variant's `interface`):
- GL: texture `unit` per input (the sources carry the same layout(binding)); a sampler per
  reader input's `filter` (nearest / linear), clamp to edge; uniforms set by name with the
  manifest's default values, `sg_size` = the pass's size; output N = colour attachment
  `location`, cleared to 0; one full-screen triangle with the shipped vertex program
  (`interface.draw.vertex_program`, one of the manifest's `support` files); no blend, depth.
- OpenCL: arguments in `kernel_args` order (images, values, float4 output buffers zeroed,
  int2 sg_size), built with `build_options`, global size (w, h), row y at y * w.
Rows: row 0 of every array is the bottom row of the picture (the pack's `conventions`) on
both APIs; only the PNG writer flips (PNG stores the top row first).

`--exact-filtering` compiles every program with SG_EXACT_FILTERING (the exact bilinear form
the pack ships beside the hardware one; shadergen's validation runs linearly filtered passes
in it). Without it, programs use the device's texture filter, as an engine would ship them.

External inputs (the frame's resources no pass writes: the engine's G-buffer, back
buffers...). Unless read from `--externals FILE.npz` (arrays (H, W, 4) float32 named by
resource name, at the resource's size), each is made here from its kind (the resource's
`kind`: a kind read at two sizes, `semi_scene_id` and `semi_scene_id@0.5`, is one picture at
two resolutions, as an engine's would be), format and size: for channel c,
    value = 0.5 + 0.2 sin(2 pi (a1 u + b1 v) + p1) + 0.2 sin(2 pi (a2 u + b2 v) + p2),
u, v = texel centre / size in [0, 1], the frequencies a, b in [0.5, 3) cycles per image and
phases p from crc32 of "kind:format:c:k" -- deterministic, finite, smooth at any size, in
[0.1, 0.9]: inside every format's range, and away from 0 (a roughness or a length of 0
divides by 0 in some techniques), then quantized to the resource's format. The values are
not a physical scene (a normal is not unit length): an engine's buffers would be.
`--dump-externals FILE.npz` writes the externals as used (after quantization).

Output: one PNG per frame output, IMG_DIR/<output>.png, 8-bit RGB: clamp each of r, g, b to
[0, 1], encode sRGB (the values are linear radiance / colour), round; alpha is dropped.
`--raw` also writes IMG_DIR/<output>.npy, the float32 (H, W, 4) values as the pass wrote
them (before storage), row 0 = bottom; `--dump-resources FILE.npz` every resource a pass
wrote, likewise, named by resource (to find where two hosts part). `--sheet FILE.png`: every
output in one contact sheet (4 per row, in the manifest's order, each scaled down to 320
pixels wide and labelled).

Timing: wall clock (time.perf_counter) around the frame's passes -- uploading the externals,
every draw / dispatch, readback and storing of each pass's outputs up to the last one on the
host; context creation, program compilation and external generation are outside it. llvmpipe
and PoCL finish compiling on first use (draw-time state, work-group functions), so one
untimed frame runs first; `--repeat N` (default 1) times N frames and prints the best;
`--passes` adds each pass's share: its draw / dispatch with readback, and the host's
storing of its outputs (quantize + upload).

Devices, as shadergen picks them: SHADERGEN_GL_BACKEND (moderngl context backend, default
egl) and SHADERGEN_GL_DEVICE (EGL device index); SHADERGEN_CL_PLATFORM (substring of the
platform name, default PoCL, else the first platform) and SHADERGEN_CL_DEVICE (index).

Exit codes: 0 rendered; 1 a program failed to compile or run; 2 bad arguments or a pack the
host cannot render (missing file or field, a read without a binding, wrong externals);
3 the target's API or device is not available here.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import struct
import sys
import time
import zlib
from pathlib import Path

import numpy as np

EXACT = "SG_EXACT_FILTERING"
EXIT_RUN, EXIT_PACK, EXIT_BACKEND = 1, 2, 3


class HostError(Exception):
    def __init__(self, message: str, code: int = EXIT_PACK):
        super().__init__(message)
        self.code = code


# ---------------------------------------------------------------- the pack, checked

def scaled(size, scale: float) -> tuple[int, int]:
    return max(1, round(size[0] * scale)), max(1, round(size[1] * scale))


def sized(entry: dict, what: str, size) -> tuple[int, int]:
    """A pass's or resource's size: its fixed `size` [w, h] where the manifest gives one (a
    technique's frame_size: the Navier-Stokes grid), else its `scale` of the frame's."""
    if "size" not in entry:
        return scaled(size, field(entry, "scale", what, (int, float)))
    fixed = entry["size"]
    if (not isinstance(fixed, list) or len(fixed) != 2
            or not all(isinstance(d, int) and d >= 1 for d in fixed)):
        raise HostError(f"manifest: {what}: 'size' is not [width, height] (positive integers)")
    return fixed[0], fixed[1]


def field(obj, key, what: str, kind=None):
    """obj[key], or a HostError naming what is missing (a malformed pack is a message)."""
    if not isinstance(obj, dict) or key not in obj:
        raise HostError(f"manifest: {what} has no '{key}'")
    value = obj[key]
    if kind is not None and not isinstance(value, kind):
        raise HostError(f"manifest: {what}: '{key}' is not a {kind.__name__}")
    return value


def load_manifest(pack: Path) -> dict:
    try:
        m = json.loads((pack / "manifest.json").read_text(encoding="utf-8"))
    except (OSError, ValueError) as e:
        raise HostError(f"cannot read {pack / 'manifest.json'}: {e}")
    if not isinstance(m, dict) or not isinstance(m.get("frame"), dict):
        raise HostError(f"{pack}: the manifest has no frame (the scene declares no "
                        f"`output NAME = ...`): nothing to render")
    return m


def read_text(pack: Path, rel: str) -> str:
    path = (pack / rel).resolve()
    if pack.resolve() not in path.parents:
        raise HostError(f"manifest: file {rel!r} lies outside the pack")
    try:
        return path.read_text(encoding="utf-8")
    except OSError as e:
        raise HostError(f"cannot read {rel} from the pack: {e.strerror}")


def plan(m: dict, pack: Path, target: str, size) -> tuple[list[dict], dict]:
    """The passes to run, each with its program, interface and sizes, checked against the
    graph so that every read has a binding and every write an output; and the resources."""
    frame = m["frame"]
    resources = {field(r, "name", "a frame resource", str): r
                 for r in field(frame, "resources", "frame", list)}
    for name, r in resources.items():
        if field(r, "format", f"resource {name}", str) not in FORMATS:
            raise HostError(f"manifest: resource {name}: unknown format {r['format']!r}")
        r["size"] = sized(r, f"resource {name}", size)
    # by use, not by file: materials that share a program share its file, not its uniforms
    variants = {(v.get("target"), v.get("material"), v.get("slot")): v
                for v in field(m, "variants", "manifest", list) if isinstance(v, dict)}
    jobs, ready = [], {n for n, r in resources.items() if r.get("external")}
    for p in field(frame, "passes", "frame", list):
        pid = field(p, "id", "a pass", str)
        programs = field(p, "programs", f"pass {pid}", dict)
        if target not in programs:
            raise HostError(f"pass {pid} has no {target} program (the pack's targets: "
                            f"{', '.join(m.get('targets', []))})")
        v = variants.get((target, p.get("material"), p.get("slot")))
        if v is None or v.get("file") != programs[target]:
            raise HostError(f"pass {pid}: no {target} variant for {programs[target]}")
        job = {"id": pid, "file": programs[target], "variant": v,
               "interface": field(v, "interface", programs[target], dict),
               "size": sized(p, f"pass {pid}", size),
               "reads": field(p, "reads", f"pass {pid}", dict),
               "writes": field(p, "writes", f"pass {pid}", dict)}
        check_wiring(job, resources, target)
        (check_cl if target == "opencl" else check_gl)(job)
        for name, res in job["reads"].items():
            if res not in ready:
                raise HostError(f"pass {pid} input '{name}' reads {res} before any pass "
                                f"before it writes it (the manifest's pass order)")
        ready.update(job["writes"].values())
        jobs.append(job)
    return jobs, resources


def check_wiring(job: dict, resources: dict, target: str) -> None:
    """Every input the pass reads is bound by the interface (and nothing else is), every
    output it writes is one the program declares, every resource exists."""
    it, pid = job["interface"], job["id"]
    tex = {field(t, "name", f"{job['file']}: a texture", str): t
           for t in field(it, "textures", f"{job['file']} interface", list)}
    for name, res in job["reads"].items():
        if name not in tex:
            raise HostError(f"pass {pid} reads input '{name}' ({res}) but the {target} "
                            f"interface of {job['file']} has no texture binding '{name}'")
        if res not in resources:
            raise HostError(f"pass {pid} input '{name}' reads {res}, which is no resource "
                            f"of the frame")
        if tex[name].get("format") != resources[res]["format"]:
            raise HostError(f"pass {pid} input '{name}' reads {res}, stored "
                            f"{resources[res]['format']}, but {job['file']} declares "
                            f"{tex[name].get('format')}")
    for name in tex:
        if name not in job["reads"]:
            raise HostError(f"{job['file']} binds texture '{name}' but pass {pid} reads "
                            f"nothing into it")
    outs = {field(o, "name", f"{job['file']}: an output", str)
            for o in field(it, "outputs", f"{job['file']} interface", list)}
    for name, res in job["writes"].items():
        if name not in outs:
            raise HostError(f"pass {pid} writes '{name}' but {job['file']} declares no "
                            f"output '{name}'")
        if res not in resources:
            raise HostError(f"pass {pid} writes {res}, which is no resource of the frame")
    job["textures"] = tex


def check_gl(job: dict) -> None:
    """The GL interface fields the host binds by: texture units, output locations 0..n-1."""
    it, f = job["interface"], job["file"]
    for name, t in job["textures"].items():
        field(t, "unit", f"{f} texture '{name}'", int)
    locs = sorted(field(o, "location", f"{f} output '{o['name']}'", int) for o in it["outputs"])
    if locs != list(range(len(locs))):
        raise HostError(f"{f}: output locations {locs} are not 0..{len(locs) - 1}")
    field(field(it, "draw", f"{f} interface", dict), "vertex_program", f"{f} draw", str)


def check_cl(job: dict) -> None:
    """Every kernel argument is an image of a texture, a value, or an output buffer, and
    every texture and output has one."""
    it, f = job["interface"], job["file"]
    tex = {field(t, "index", f"{f} texture '{n}'", int) for n, t in job["textures"].items()}
    outs = {field(o, "index", f"{f} output '{o['name']}'", int) for o in it["outputs"]}
    seen = {"image2d_t": set(), "buffer": set()}
    args = field(it, "kernel_args", f"{f} interface", list)
    order = sorted(args, key=lambda a: field(a, "index", f"{f} kernel argument", int))
    for n, a in enumerate(order):
        what = f"{f} kernel argument {a.get('name')!r}"
        if a["index"] != n:
            raise HostError(f"{f}: kernel argument indices are not 0..{len(args) - 1}")
        kind = field(a, "kind", what, str)
        if kind == "image2d_t":
            seen[kind].add(field(a, "texture", what, int))
        elif kind == "buffer":
            seen[kind].add(field(a, "output", what, int))
        elif kind != "value":
            raise HostError(f"{what}: unknown kind {kind!r}")
    if seen["image2d_t"] != tex or seen["buffer"] != outs:
        raise HostError(f"{f}: kernel_args do not pass every texture as an image and every "
                        f"output as a buffer exactly once")


def uniform_values(job: dict) -> dict:
    """Uniform name -> value: the manifest's defaults, sg_size = the pass's size."""
    defaults = {u.get("name"): u.get("default") for u in job["variant"].get("uniforms", [])}
    out = {}
    for u in field(job["interface"], "uniforms", f"{job['file']} interface", list):
        name = field(u, "name", f"{job['file']}: a uniform", str)
        if name == "sg_size":
            out[name] = tuple(job["size"])
        elif defaults.get(name) is None:
            raise HostError(f"{job['file']}: uniform {name} has no default value in the "
                            f"variant's `uniforms`")
        else:
            out[name] = defaults[name]
    return out


# ---------------------------------------------------------------- storage formats

FORMATS = ("unorm8", "float16", "float32")


def quantize(a: np.ndarray, fmt: str) -> np.ndarray:
    """What storing `a` in `fmt` reads back, as float32 (shadergen's inputs.quantize)."""
    a = np.asarray(a, np.float32)
    if fmt == "unorm8":
        return (np.round(np.clip(a, 0.0, 1.0) * 255.0) / 255.0).astype(np.float32)
    if fmt == "float16":
        return a.astype(np.float16).astype(np.float32)
    return a


def storage(a: np.ndarray, fmt: str) -> np.ndarray:
    """The texels of quantize(a, fmt) in the format itself: uint8 k, float16, float32."""
    a = np.ascontiguousarray(a, np.float32)
    if fmt == "unorm8":
        return np.round(np.clip(a, 0.0, 1.0) * 255.0).astype(np.uint8)
    return a.astype(np.float16) if fmt == "float16" else a


# ---------------------------------------------------------------- external inputs

def _unit(*parts) -> float:
    return zlib.crc32(":".join(map(str, parts)).encode()) / 2.0 ** 32


def pattern(kind: str, fmt: str, size) -> np.ndarray:
    """The procedural (H, W, 4) float32 pattern of an external resource (module docstring)."""
    w, h = size
    u = ((np.arange(w) + 0.5) / w)[None, :]
    v = ((np.arange(h) + 0.5) / h)[:, None]
    out = np.empty((h, w, 4), np.float64)
    for c in range(4):
        val = 0.5
        for k in (1, 2):
            a, b, p = (_unit(kind, fmt, c, k, x) for x in "abp")
            val = val + 0.2 * np.sin(2 * math.pi * ((0.5 + 2.5 * a) * u + (0.5 + 2.5 * b) * v
                                                    + p))
        out[..., c] = val
    return out.astype(np.float32)


def externals(resources: dict, npz: str | None) -> dict[str, np.ndarray]:
    ext = {n: r for n, r in resources.items() if r.get("external")}
    given = {}
    if npz:
        try:
            with np.load(npz) as f:
                given = {k: f[k] for k in f.files}
        except (OSError, ValueError) as e:
            raise HostError(f"cannot read --externals {npz}: {e}")
    out = {}
    for name, r in ext.items():
        w, h = r["size"]
        a = given.get(name)
        if a is None:
            if npz:
                raise HostError(f"--externals {npz} has no array '{name}' ({w}x{h})")
            a = pattern(r.get("kind") or name, r["format"], (w, h))
        if a.shape != (h, w, 4):
            raise HostError(f"--externals: '{name}' is {a.shape}, the frame needs "
                            f"({h}, {w}, 4) at this size")
        out[name] = quantize(a, r["format"])
    return out


# ---------------------------------------------------------------- GL (glsl, glsl_es)

class GLHost:
    def __init__(self, pack: Path, target: str, exact: bool):
        try:
            import moderngl
        except ImportError as e:
            raise HostError(f"{target}: moderngl is not installed ({e})", EXIT_BACKEND)
        self.mgl, self.pack, self.target, self.exact = moderngl, pack, target, exact
        kw = {"require": 450}
        backend = os.environ.get("SHADERGEN_GL_BACKEND", "egl")
        if backend:
            kw["backend"] = backend
        if os.environ.get("SHADERGEN_GL_DEVICE"):
            kw["device_index"] = env_index("SHADERGEN_GL_DEVICE")
        try:
            self.ctx = moderngl.create_standalone_context(**kw)
        except Exception as e:       # moderngl raises plain Exception for a missing driver
            raise HostError(f"{target}: no OpenGL 4.5 context ({backend or 'default'}): {e}",
                            EXIT_BACKEND)
        if target == "glsl_es" and "GL_ARB_ES3_1_compatibility" not in self.ctx.extensions:
            raise HostError("glsl_es: the context lacks GL_ARB_ES3_1_compatibility",
                            EXIT_BACKEND)
        self.programs, self.samplers = {}, {}
        self._dtype = {"unorm8": "f1", "float16": "f2", "float32": "f4"}

    def device(self) -> str:
        i = self.ctx.info
        return f"{i['GL_RENDERER']} / {i['GL_VERSION']}"

    def compile(self, job: dict) -> None:
        if job["file"] in self.programs:
            return
        draw = field(job["interface"], "draw", f"{job['file']} interface", dict)
        vert = read_text(self.pack, field(draw, "vertex_program", f"{job['file']} draw", str))
        frag = read_text(self.pack, job["file"])
        if self.exact:
            frag = with_define(frag, EXACT)
        try:
            self.programs[job["file"]] = self.ctx.program(vertex_shader=vert,
                                                          fragment_shader=frag)
        except Exception as e:
            raise HostError(f"{job['file']}: does not compile on {self.device()}:\n{e}",
                            EXIT_RUN)

    def upload(self, a: np.ndarray, fmt: str):
        h, w = a.shape[:2]
        return self.ctx.texture((w, h), 4, storage(a, fmt).tobytes(), dtype=self._dtype[fmt])

    def sampler(self, filt: str):
        if filt not in self.samplers:
            f = self.mgl.LINEAR if filt == "linear" else self.mgl.NEAREST
            self.samplers[filt] = self.ctx.sampler(filter=(f, f), repeat_x=False,
                                                   repeat_y=False)
        return self.samplers[filt]

    def run(self, job: dict, inputs: dict) -> dict[str, np.ndarray]:
        prog, (w, h) = self.programs[job["file"]], job["size"]
        for name, t in job["textures"].items():
            unit = field(t, "unit", f"{job['file']} texture {name}", int)
            inputs[name].use(location=unit)
            self.sampler(t.get("filter", "nearest")).use(location=unit)
        for name, value in job["uniforms"].items():
            if name in prog:                       # the compiler may drop an unused one
                prog[name].value = tuple(value) if isinstance(value, (list, tuple)) else value
        outs = sorted(job["interface"]["outputs"], key=lambda o: o["location"])
        colors = [self.ctx.texture((w, h), 4, dtype="f4") for _ in outs]
        fbo = self.ctx.framebuffer(color_attachments=colors)
        try:
            fbo.use()
            self.ctx.viewport = (0, 0, w, h)
            self.ctx.disable(self.mgl.BLEND | self.mgl.DEPTH_TEST | self.mgl.CULL_FACE)
            fbo.clear(0.0, 0.0, 0.0, 0.0)
            vao = self.ctx.vertex_array(prog, [])
            vao.render(self.mgl.TRIANGLES, vertices=3)
            vao.release()
            return {o["name"]: np.frombuffer(fbo.read(components=4, dtype="f4",
                                                      attachment=o["location"]),
                                             np.float32).reshape(h, w, 4).copy()
                    for o in outs}
        finally:
            fbo.release()
            for c in colors:
                c.release()

    def release(self, handle) -> None:
        handle.release()


def env_index(var: str) -> int:
    """A device index from the environment (0 when unset), as shadergen's runners read it."""
    text = os.environ.get(var, "").strip()
    if not text:
        return 0
    if not text.isdigit():
        raise HostError(f"{var}={text!r} is not a device index")
    return int(text)


def with_define(source: str, name: str) -> str:
    """`#define name` after the #version line (GLSL wants #version first)."""
    lines = source.split("\n")
    for i, line in enumerate(lines):
        if line.lstrip().startswith("#version"):
            return "\n".join(lines[:i + 1] + [f"#define {name}"] + lines[i + 1:])
    return f"#define {name}\n" + source


# ---------------------------------------------------------------- OpenCL

class CLHost:
    def __init__(self, pack: Path, exact: bool):
        try:
            import pyopencl as cl
        except ImportError as e:
            raise HostError(f"opencl: pyopencl is not installed ({e})", EXIT_BACKEND)
        self.cl, self.pack, self.exact = cl, pack, exact
        asked = os.environ.get("SHADERGEN_CL_PLATFORM")
        want = (asked or "portable computing language").lower()
        want = "portable computing language" if want == "pocl" else want
        try:
            platforms = cl.get_platforms()
        except cl.Error as e:
            raise HostError(f"opencl: no OpenCL platform: {e}", EXIT_BACKEND)
        chosen = [p for p in platforms if want in p.name.lower()] or \
            ([] if asked else platforms[:1])
        if not chosen:
            raise HostError(f"opencl: no platform matches SHADERGEN_CL_PLATFORM={asked!r}",
                            EXIT_BACKEND)
        devices, idx = chosen[0].get_devices(), env_index("SHADERGEN_CL_DEVICE")
        if idx >= len(devices) or not devices[idx].image_support:
            raise HostError(f"opencl: {chosen[0].name} has no device {idx} with image "
                            f"support", EXIT_BACKEND)
        self.dev = devices[idx]
        self.ctx = cl.Context([self.dev])
        self.queue = cl.CommandQueue(self.ctx)
        self.kernels = {}
        ct = cl.channel_type
        self._format = {"unorm8": ct.UNORM_INT8, "float16": ct.HALF_FLOAT, "float32": ct.FLOAT}

    def device(self) -> str:
        return f"{self.dev.platform.name} / {self.dev.name}"

    def compile(self, job: dict) -> None:
        if job["file"] in self.kernels:
            return
        it = job["interface"]
        opts = list(field(it, "build_options", f"{job['file']} interface", list))
        if self.exact:
            opts.append(f"-D {EXACT}")
        prog = self.cl.Program(self.ctx, read_text(self.pack, job["file"]))
        try:
            prog.build(options=opts)
        except self.cl.RuntimeError as e:
            log = prog.get_build_info(self.dev, self.cl.program_build_info.LOG)
            raise HostError(f"{job['file']}: does not build on {self.device()}:\n"
                            f"{(log or '').strip() or e}", EXIT_RUN)
        entry = field(it, "entry", f"{job['file']} interface", str)
        self.kernels[job["file"]] = self.cl.Kernel(prog, entry)

    def upload(self, a: np.ndarray, fmt: str):
        cl, h, w = self.cl, a.shape[0], a.shape[1]
        make = getattr(cl, "create_image", cl.Image)     # pyopencl >= 2024.3: create_image
        return make(self.ctx, cl.mem_flags.READ_ONLY | cl.mem_flags.COPY_HOST_PTR,
                    cl.ImageFormat(cl.channel_order.RGBA, self._format[fmt]),
                    shape=(w, h), hostbuf=storage(a, fmt))

    def run(self, job: dict, inputs: dict) -> dict[str, np.ndarray]:
        cl, (w, h) = self.cl, job["size"]
        by_index = {t["index"]: n for n, t in job["textures"].items()}
        outs = {o["index"]: o["name"] for o in job["interface"]["outputs"]}
        args, bufs = [], {}
        for a in sorted(field(job["interface"], "kernel_args", job["file"], list),
                        key=lambda a: a["index"]):
            kind = a.get("kind")
            if kind == "image2d_t":
                args.append(inputs[by_index[a["texture"]]])
            elif kind == "buffer":
                buf = cl.Buffer(self.ctx, cl.mem_flags.READ_WRITE | cl.mem_flags.COPY_HOST_PTR,
                                hostbuf=np.zeros((h, w, 4), np.float32))
                bufs[outs[a["output"]]] = buf
                args.append(buf)
            elif kind == "value":
                args.append(cl_value(a, job["uniforms"].get(a["name"]), job["file"]))
            else:
                raise HostError(f"{job['file']}: kernel argument {a.get('name')}: "
                                f"unknown kind {kind!r}")
        try:
            self.kernels[job["file"]](self.queue, (w, h), None, *args)
        except self.cl.Error as e:
            raise HostError(f"{job['file']}: kernel launch failed: {e}", EXIT_RUN)
        out = {}
        for name, buf in bufs.items():
            out[name] = np.empty((h, w, 4), np.float32)
            cl.enqueue_copy(self.queue, out[name], buf)
        self.queue.finish()
        return out

    def release(self, handle) -> None:
        handle.release()


def cl_value(arg: dict, value, file: str):
    """A by-value kernel argument: float / int scalars, floatN / intN vectors (a 3-vector
    is 16 bytes in OpenCL C, so it is padded to 4)."""
    typ = arg.get("type", "")
    if value is None:
        raise HostError(f"{file}: kernel argument {arg.get('name')} has no value")
    base = typ.rstrip("234")
    n = int(typ[len(base):] or 1)
    dtype = {"float": np.float32, "int": np.int32, "uint": np.uint32}.get(base)
    if dtype is None:
        raise HostError(f"{file}: kernel argument {arg['name']}: unknown type {typ!r}")
    if n == 1:
        return dtype(value)
    v = np.zeros(4 if n == 3 else n, dtype)
    v[:n] = value
    return v


# ---------------------------------------------------------------- the frame

def render(host, jobs: list[dict], resources: dict, ext: dict):
    """Run every pass in order on what the passes before it stored; returns the raw
    (as written, float32) values of every produced resource, and per pass the wall ms of
    its run with readback (which waits for the device) and of storing its outputs."""
    handles, raw, ms = {}, {}, []
    try:
        for name, a in ext.items():
            handles[name] = host.upload(a, resources[name]["format"])
        for job in jobs:
            t0 = time.perf_counter()
            inputs = {i: handles[r] for i, r in job["reads"].items()}
            out = host.run(job, inputs)
            t1 = time.perf_counter()
            for o, r in job["writes"].items():
                raw[r] = out[o]
                handles[r] = host.upload(quantize(out[o], resources[r]["format"]),
                                         resources[r]["format"])
            ms.append((job["id"], (t1 - t0) * 1e3, (time.perf_counter() - t1) * 1e3))
    finally:
        for h in handles.values():
            host.release(h)
    return raw, ms


# ---------------------------------------------------------------- images

def srgb8(a: np.ndarray) -> np.ndarray:
    """(H, W, >=3) linear float, row 0 = bottom -> (H, W, 3) uint8 sRGB, top row first."""
    c = np.clip(np.nan_to_num(a[..., :3].astype(np.float64), nan=0.0), 0.0, 1.0)
    s = np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)
    return np.round(s * 255.0).astype(np.uint8)[::-1]


def write_png(path: Path, rgb: np.ndarray) -> None:
    """An 8-bit RGB PNG (PNG spec: IHDR, one zlib IDAT, IEND); every row with filter 1 (Sub:
    each byte minus the same channel's byte to its left), which halves smooth pictures."""
    h, w = rgb.shape[:2]

    def chunk(kind: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))
    sub = np.diff(np.asarray(rgb, np.int16), axis=1, prepend=0).astype(np.uint8)  # mod 256
    rows = np.concatenate([np.ones((h, 1), np.uint8), sub.reshape(h, w * 3)], axis=1)
    path.write_bytes(b"\x89PNG\r\n\x1a\n"
                     + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                     + chunk(b"IDAT", zlib.compress(rows.tobytes(), 6))
                     + chunk(b"IEND", b""))


# 3x5 glyphs (rows top to bottom, 3 bits each) for the contact sheet's labels
_FONT = dict(zip("abcdefghijklmnopqrstuvwxyz_0123456789", [
    "010101111101101", "110101110101110", "011100100100011", "110101101101110",
    "111100110100111", "111100110100100", "011100101101011", "101101111101101",
    "111010010010111", "001001001101010", "101101110101101", "100100100100111",
    "101111111101101", "110101101101101", "010101101101010", "110101110100100",
    "010101101110011", "110101110101101", "011100010001110", "111010010010010",
    "101101101101111", "101101101101010", "101101111111101", "101101010101101",
    "101101010010010", "111001010100111", "000000000000111", "111101101101111",
    "010110010010111", "110001010100111", "110001010001110", "101101111001001",
    "111100110001110", "011100110101010", "111001010010010", "010101010101010",
    "010101011001110"]))


def label(img: np.ndarray, text: str, x0: int, y0: int, px: int = 2) -> None:
    """Draw `text` (top-first image) in white on a black box at (x0, y0)."""
    w = (4 * len(text) + 1) * px
    img[y0:y0 + 7 * px, x0:x0 + w] = 0
    for n, ch in enumerate(text.lower()):
        bits = _FONT.get(ch, "0" * 15)
        for r in range(5):
            for c in range(3):
                if bits[3 * r + c] == "1":
                    y, x = y0 + (r + 1) * px, x0 + (4 * n + c + 1) * px
                    img[y:y + px, x:x + px] = 255


def contact_sheet(images: list[tuple[str, np.ndarray]], tile_w: int = 320,
                  cols: int = 4) -> np.ndarray:
    """The outputs' PNG images (top-first uint8) scaled to `tile_w` wide (box average over
    the texels each tile pixel covers), `cols` per row, labelled."""
    h0, w0 = images[0][1].shape[:2]
    tile_w = min(tile_w, w0)              # scale down only: each tile pixel averages >= 1 texel
    tile_h = max(1, round(h0 * tile_w / w0))
    rows = -(-len(images) // cols)
    sheet = np.zeros((rows * tile_h, cols * tile_w, 3), np.uint8)
    for n, (name, img) in enumerate(images):
        ys = (np.arange(tile_h + 1) * img.shape[0]) // tile_h
        xs = (np.arange(tile_w + 1) * img.shape[1]) // tile_w
        acc = np.add.reduceat(np.add.reduceat(img.astype(np.float64), ys[:-1], 0),
                              xs[:-1], 1)
        count = np.diff(ys)[:, None, None] * np.diff(xs)[None, :, None]
        y, x = (n // cols) * tile_h, (n % cols) * tile_w
        sheet[y:y + tile_h, x:x + tile_w] = np.round(acc / count).astype(np.uint8)
        label(sheet, name, x + 4, y + 4)
    return sheet


# ---------------------------------------------------------------- command line

def parse_size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(x) for x in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size {text!r} is not WxH (e.g. 1280x720)")
    if not (1 <= w <= 16384 and 1 <= h <= 16384):
        raise argparse.ArgumentTypeError(f"size {text!r} out of range")
    return w, h


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("pack", type=Path)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--target", default="glsl", choices=["glsl", "glsl_es", "opencl"])
    ap.add_argument("--size", type=parse_size, default=(1280, 720))
    ap.add_argument("--externals")
    ap.add_argument("--dump-externals")
    ap.add_argument("--raw", action="store_true")
    ap.add_argument("--dump-resources", help="every produced resource's raw values (.npz)")
    ap.add_argument("--exact-filtering", action="store_true")
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--sheet", type=Path)
    ap.add_argument("--passes", action="store_true", help="print each pass's time too")
    args = ap.parse_args(argv)
    try:
        return run(args)
    except HostError as e:
        print(f"render.py: error: {e}", file=sys.stderr)
        return e.code
    except (KeyError, TypeError, IndexError, AttributeError) as e:
        # a manifest field of the wrong shape that the checks above did not name
        print(f"render.py: error: malformed manifest: {type(e).__name__}: {e}",
              file=sys.stderr)
        return EXIT_PACK


def run(args) -> int:
    m = load_manifest(args.pack)
    jobs, resources = plan(m, args.pack, args.target, args.size)
    outputs = [(field(o, "name", "a frame output", str), field(o, "resource", "output", str))
               for o in field(m["frame"], "outputs", "frame", list)]
    for name, res in outputs:
        if not any(res in j["writes"].values() for j in jobs):
            raise HostError(f"frame output {name} reads {res}, which no pass writes")
    for job in jobs:
        job["uniforms"] = uniform_values(job)
    ext = externals(resources, args.externals)
    host = CLHost(args.pack, args.exact_filtering) if args.target == "opencl" else \
        GLHost(args.pack, args.target, args.exact_filtering)
    for job in jobs:
        host.compile(job)
    # llvmpipe and PoCL compile draw-time state / work-group functions on first use: one
    # untimed frame first, so that the timed ones exclude compilation
    t0 = time.perf_counter()
    raw, _ = render(host, jobs, resources, ext)
    print(f"first frame (with the drivers' lazy compilation): "
          f"{(time.perf_counter() - t0) * 1e3:.1f} ms")
    times, best = [], None
    for _ in range(max(1, args.repeat)):
        t0 = time.perf_counter()
        raw, ms = render(host, jobs, resources, ext)
        times.append((time.perf_counter() - t0) * 1e3)
        best = ms if times[-1] == min(times) else best
    print(f"render: {min(times):.1f} ms per frame (best of {len(times)}; {len(jobs)} passes, "
          f"{args.size[0]}x{args.size[1]}, {args.target})")
    if args.passes:
        print("  run+readback  store  pass")
        for pid, run_ms, store_ms in best:
            print(f"  {run_ms:9.1f} ms {store_ms:6.1f} ms  {pid}")
        print(f"  {sum(t[1] for t in best):9.1f} ms {sum(t[2] for t in best):6.1f} ms  total")
    print(f"device: {host.device()}")
    write_outputs(args, outputs, raw, ext)
    return 0


def write_outputs(args, outputs, raw, ext) -> None:
    args.out.mkdir(parents=True, exist_ok=True)
    pictures = []
    for name, res in outputs:
        png = srgb8(raw[res])
        write_png(args.out / f"{name}.png", png)
        pictures.append((name, png))
        if args.raw:
            np.save(args.out / f"{name}.npy", raw[res])
    if args.dump_externals:
        np.savez_compressed(args.dump_externals, **ext)
    if args.dump_resources:
        np.savez_compressed(args.dump_resources, **raw)
    if args.sheet:
        write_png(args.sheet, contact_sheet(pictures))


if __name__ == "__main__":
    sys.exit(main())
