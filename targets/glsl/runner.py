"""GLSL on a headless OpenGL 4.5 context (moderngl; EGL by default): fragment passes and
compute passes, one interface.

The runner of the glsl target (target.toml `runner = "glsl"`; glsl_es's derives from it).

Device: the spec ``"[backend][:index]"`` (shadergen.runners.base), else SHADERGEN_GL_BACKEND
(moderngl's context backend: egl, or empty for the platform default) and SHADERGEN_GL_DEVICE
(an EGL device index).

Conventions, identical for both stages and matching the OpenCL runner: textures are RGBA
float32 (inputs are quantized before upload, so 8-bit/half inputs carry the same values),
clamp to edge, nearest or linear as declared; row 0 of every array is pixel y 0 (GL's bottom
row), uploaded and read back unflipped.

- Fragment pass (``stage = "frag"``): a full-screen triangle; output i is colour attachment
  ``layout(location = i)``, cleared to 0 (so a discarded pixel reads 0).
- Vertex program (``stage = "vert"``, a geometry pass's): run once per vertex over the
  input arrays as vertex buffers, outputs captured by transform feedback (``_vertex``).
- Compute pass (``stage = "comp"``, or a source declaring ``layout(local_size_x = ...) in;``):
  output ``<o>`` is the image uniform ``sg_img_<o>`` (``layout(rgba32f) writeonly image2D``),
  cleared to 0; the runner dispatches ceil(size / local_size) groups, the shader guards
  ``gl_GlobalInvocationID.xy < sg_size``.
"""
from __future__ import annotations

import os
import re
import time

import numpy as np

from shadergen.runners.base import (PROBE_N, BackendUnavailable, CompileError, PassTimes,
                                    copy_texels,
                                    Runner, RunRequest, env_index, parse_device, stored,
                                    wall_vertex_times, with_defines)

# moderngl texture dtypes of the stored formats: RGBA8 (normalized), RGBA16F, RGBA32F
_DTYPE = {"unorm8": "f1", "float16": "f2", "float32": "f4"}

# The linear-filter probe (Runner.filter_weights): pixel i samples between the two texels
# of `t` at fraction (i + 0.37) / PROBE_N.
_PROBE = f"""#version 450 core
uniform sampler2D t;
out vec4 o;
void main() {{
    float f = (gl_FragCoord.x - 0.13) / {PROBE_N}.0;
    o = texture(t, vec2((0.5 + f) * 0.5, 0.5));
}}
"""
# The bandwidth probe (Runner.copy_request): texel in, texel out.
_COPY = """#version 450 core
layout(binding = 0) uniform sampler2D t;
layout(location = 0) out vec4 o;
void main() { o = texelFetch(t, ivec2(gl_FragCoord.xy), 0); }
"""
# Drivers that run shaders on the CPU: their TIME_ELAPSED misleads (llvmpipe reported 6.8 ms
# for a pass that took 146 ms wall, issue #19), so passes are timed on the wall clock there.
_CPU_RENDERERS = ("llvmpipe", "softpipe", "swiftshader", "software rasterizer")


def _empty_fragment(outputs: int) -> str:
    """A pass writing 0 to `outputs` colour attachments: what a draw costs without a shader."""
    decl = "".join(f"layout(location = {i}) out vec4 o{i};\n" for i in range(outputs))
    body = "".join(f" o{i} = vec4(0.0);" for i in range(outputs))
    return f"#version 450 core\n{decl}void main() {{{body} }}\n"


def _empty_compute(outputs: int, local) -> str:
    decl = "".join(f"layout(rgba32f, binding = {i}) writeonly uniform image2D sg_img_o{i};\n"
                   for i in range(outputs))
    body = "".join(f" imageStore(sg_img_o{i}, ivec2(gl_GlobalInvocationID.xy), vec4(0.0));"
                   for i in range(outputs))
    return (f"#version 450 core\nlayout(local_size_x = {local[0]}, local_size_y = {local[1]})"
            f" in;\n{decl}void main() {{{body} }}\n")


def vertex_source(target: str) -> str:
    """The target's full-screen vertex program (target.toml [vertex]): the file the pack
    ships is the one validation draws with."""
    from shadergen.target import targets
    return targets()[target].vertex_program[1]


_LOCAL_SIZE = re.compile(r"layout\s*\(([^)]*\blocal_size_[xyz]\b[^)]*)\)\s*in\s*;")


def compute_local_size(source: str) -> tuple[int, int, int] | None:
    """The work-group size a compute shader declares, or None for a non-compute source."""
    m = _LOCAL_SIZE.search(re.sub(r"//[^\n]*|/\*.*?\*/", "", source, flags=re.S))
    if not m:
        return None
    dims = dict(re.findall(r"local_size_([xyz])\s*=\s*(\d+)", m.group(1)))
    return tuple(int(dims.get(a, 1)) for a in "xyz")


def _image_uniform(prog, output: str) -> str:
    """The image uniform of `output`: sg_img_<output>, else the one uniform named <output>
    or ending in _<output>."""
    if f"sg_img_{output}" in prog:
        return f"sg_img_{output}"
    names = [n for n in prog if n == output or n.endswith(f"_{output}")]
    if len(names) != 1:
        raise CompileError(f"compute shader has no image uniform sg_img_{output} for output "
                           f"{output!r}")
    return names[0]


class GLSLRunner(Runner):
    name = "glsl"

    def __init__(self, device: str | None = None):
        try:
            import moderngl
        except ImportError as e:
            raise BackendUnavailable(f"moderngl is not installed ({e})")
        name, index = parse_device(device)
        backend = name if name is not None else os.environ.get("SHADERGEN_GL_BACKEND", "egl")
        if index is None:
            index = env_index("SHADERGEN_GL_DEVICE")
        kw = {"require": 450}
        if backend:
            kw["backend"] = backend
        if index is not None:
            kw["device_index"] = index
        try:
            self.ctx = moderngl.create_standalone_context(**kw)
        except Exception as e:  # moderngl raises plain Exception for a missing driver
            raise BackendUnavailable(f"no OpenGL 4.5 context ({backend or 'default'}"
                                     f"{'' if index is None else f' device {index}'}): {e}")
        self._programs: dict[str, object] = {}

    def describe(self) -> str:
        with self.ctx:
            i = self.ctx.info
        return f"{i['GL_RENDERER']} / {i['GL_VERSION']}"

    stores_formats = True

    def filter_weights(self, fmt: str = "float32") -> np.ndarray:
        texels = np.array([[[0, 0, 0, 1], [1, 1, 1, 1]]], np.float32)
        req = RunRequest(_PROBE, "main", (PROBE_N, 1), {"t": texels}, {"t": "linear"},
                         outputs=["o"], stage="frag", formats={"t": fmt})
        with self.ctx:
            prog = GLSLRunner._program(self, _PROBE, False)
            textures = self._bind_inputs(prog, req)
            try:
                out = self._fragment(prog, req)["o"]
            finally:
                for t in textures:
                    t.release()
        return out[0, :, 0]

    @property
    def on_cpu(self) -> bool:
        """Whether the driver runs shaders on the CPU (timed on the wall clock)."""
        with self.ctx:
            renderer = self.ctx.info["GL_RENDERER"].lower()
        return any(r in renderer for r in _CPU_RENDERERS)

    def copy_request(self, size: tuple[int, int]) -> RunRequest:
        return RunRequest(_COPY, "main", size, {"t": copy_texels(size)}, {"t": "nearest"},
                          outputs=["o"], stage="frag")

    def time_pass(self, req: RunRequest, repeat: int, warmup: int = 2) -> PassTimes:
        if req.stage == "vert":
            return wall_vertex_times(self, req, repeat, warmup)
        cpu = self.on_cpu              # before `with`: leaving a nested `with` unbinds ctx
        with self.ctx:
            return self._time_pass(req, repeat, warmup, cpu)

    def _time_pass(self, req: RunRequest, repeat: int, warmup: int, cpu: bool) -> PassTimes:
        import moderngl
        ctx, (w, h) = self.ctx, req.size
        local = None if req.stage == "frag" else compute_local_size(req.source)
        prog = self._program(with_defines(req.source, req.defines), local is not None)
        n = len(req.outputs)
        empty = GLSLRunner._program(self, _empty_compute(n, local) if local else
                                    _empty_fragment(n), local is not None)
        textures = self._bind_inputs(prog, req)
        targets = [ctx.texture((w, h), 4, dtype="f4") for _ in req.outputs]
        fbo = None if local else ctx.framebuffer(color_attachments=targets)
        vaos = [] if local else [ctx.vertex_array(p, []) for p in (prog, empty)]
        try:
            if local:
                for i, (name, img) in enumerate(zip(req.outputs, targets)):
                    img.bind_to_image(i, read=False, write=True)
                    prog[_image_uniform(prog, name)].value = i
                groups = (-(-w // local[0]), -(-h // local[1]), 1)

                def draw(which):
                    (prog, empty)[which].run(*groups)
                    ctx.memory_barrier()
            else:
                fbo.use()
                ctx.viewport = (0, 0, w, h)

                def draw(which):
                    vaos[which].render(moderngl.TRIANGLES, vertices=3)
            query = None if cpu else ctx.query(time=True)

            def timed(which) -> float:
                if query is not None:
                    with query:
                        draw(which)
                    return query.elapsed * 1e-9        # waits for the result
                t0 = time.perf_counter()
                draw(which)
                ctx.finish()
                return time.perf_counter() - t0
            for _ in range(warmup):
                draw(0)
                draw(1)
            ctx.finish()
            samples, empties = [], []
            for _ in range(repeat):        # interleaved: a load change hits both alike
                samples.append(timed(0))
                if cpu:
                    empties.append(timed(1))
            return PassTimes(samples, empties,
                             "wall-minus-empty" if cpu else "timer-query")
        finally:
            for x in vaos + textures + targets + ([fbo] if fbo else []):
                x.release()

    def _program(self, source: str, compute: bool):
        prog = self._programs.get(source)
        if prog is None:
            try:
                prog = self.ctx.compute_shader(source) if compute else \
                    self.ctx.program(vertex_shader=vertex_source(GLSLRunner.name), fragment_shader=source)
            except Exception as e:
                raise CompileError(str(e))
            self._programs[source] = prog
        return prog

    def _bind_inputs(self, prog, req: RunRequest) -> list:
        import moderngl
        textures = []
        for unit, (name, arr) in enumerate(req.textures.items()):
            th, tw = arr.shape[:2]
            fmt = req.formats.get(name, "float32")     # stored as an engine stores it
            tex = self.ctx.texture((tw, th), 4, stored(arr, fmt).tobytes(), dtype=_DTYPE[fmt])
            flt = moderngl.LINEAR if req.filters.get(name) == "linear" else moderngl.NEAREST
            tex.filter = (flt, flt)
            tex.repeat_x = tex.repeat_y = False          # clamp to edge, as OpenCL's sampler
            tex.use(unit)
            textures.append(tex)
            # no sampler uniform is set: the source's layout(binding = N) is what binds it
            # (the manifest's interface says N), so a wrong binding shows in validation
        for name, (typ, value) in req.uniforms.items():
            if name in prog:                             # the compiler may drop unused ones
                prog[name].value = tuple(value) if isinstance(value, (list, tuple)) else value
        if "sg_size" in prog:
            prog["sg_size"].value = tuple(req.size)
        return textures

    def run(self, req: RunRequest) -> dict[str, np.ndarray]:
        # Every GL call goes to the *current* context: another runner's context (glsl_es,
        # another device) may have become current since, so make ours current for the run.
        with self.ctx:
            return self._run(req)

    def _run(self, req: RunRequest) -> dict[str, np.ndarray]:
        if req.stage == "vert":
            return self._vertex(req)
        local = compute_local_size(req.source)
        if req.stage in ("comp", "compute") and local is None:
            raise CompileError("compute stage requested but the source declares no "
                               "layout(local_size_x = ...) in;")
        if req.stage == "frag":
            local = None
        prog = self._program(with_defines(req.source, req.defines), local is not None)
        textures = self._bind_inputs(prog, req)
        try:
            return self._compute(prog, req, local) if local else self._fragment(prog, req)
        finally:
            for t in textures:
                t.release()

    def _vertex_program(self, source: str, varyings: tuple[str, ...]):
        """A vertex program whose varyings transform feedback captures (no fragment
        stage: desktop GL links a program without one; the rasterizer is discarded)."""
        key = (source, varyings)
        prog = self._programs.get(key)
        if prog is None:
            try:
                prog = self.ctx.program(vertex_shader=source, varyings=list(varyings))
            except Exception as e:
                raise CompileError(str(e))
            self._programs[key] = prog
        return prog

    def _vertex(self, req: RunRequest) -> dict[str, np.ndarray]:
        """A geometry pass's vertex program per vertex (docs/geometry.md): input i of
        `textures` is vertex attribute i (vec4), one vertex per element of its (H, W, 4)
        array in row order; every output is captured by transform feedback (interleaved,
        declared order) and returned in the same (H, W, 4) shape. sg_model_view_proj is identity
        unless given as a uniform: only the captured varyings are compared here."""
        import moderngl
        ctx, (w, h) = self.ctx, req.size
        prog = self._vertex_program(with_defines(req.source, req.defines),
                                    tuple(f"sg_v_{o}" for o in req.outputs))
        n = w * h
        buffers, layout = [], []
        try:
            for name, arr in req.textures.items():
                if arr.shape[:2] != (h, w):
                    raise CompileError(f"vertex buffer {name!r} holds {arr.shape[1]}x"
                                       f"{arr.shape[0]} vertices, expected {w}x{h}")
                if name in prog:                  # an attribute the compiler kept
                    buf = ctx.buffer(np.ascontiguousarray(arr, np.float32).tobytes())
                    buffers.append(buf)
                    layout.append((buf, "4f", name))
            for name, (typ, value) in req.uniforms.items():
                if name in prog:
                    prog[name].value = tuple(value) if isinstance(value, (list, tuple)) else value
            if "sg_grid" in prog:
                prog["sg_grid"].value = (w, h)
            if "sg_model_view_proj" in prog and "sg_model_view_proj" not in req.uniforms:
                prog["sg_model_view_proj"].value = tuple(np.eye(4, dtype=np.float32).ravel())
            out = ctx.buffer(reserve=n * 16 * len(req.outputs))
            buffers.append(out)
            # a draw needs a complete framebuffer even with the rasterizer discarded (a
            # headless context has none: GL_INVALID_FRAMEBUFFER_OPERATION, nothing captured)
            fbo = ctx.simple_framebuffer((1, 1))
            buffers.append(fbo)
            fbo.use()
            vao = ctx.vertex_array(prog, layout)
            try:
                vao.transform(out, mode=moderngl.POINTS, vertices=n)
            finally:
                vao.release()
            data = np.frombuffer(out.read(), np.float32).reshape(h, w, len(req.outputs), 4)
            return {o: data[:, :, i].copy() for i, o in enumerate(req.outputs)}
        finally:
            for b in buffers:
                b.release()

    def subpixel_bits(self) -> int:
        """GL_SUBPIXEL_BITS: the window-coordinate precision vertices are snapped to."""
        with self.ctx:
            return int(self.ctx.info["GL_SUBPIXEL_BITS"])

    def draw_mesh(self, vertex_source: str, fragment_source: str,
                  attributes: dict[str, np.ndarray], indices: np.ndarray,
                  uniforms: dict[str, tuple[str, object]], view_proj: np.ndarray,
                  outputs: list[str], size: tuple[int, int],
                  pipeline: dict) -> dict[str, np.ndarray]:
        """A geometry pass as a host draws it (docs/geometry.md): the mesh's vertex buffers
        (attribute i = input i, vec4) and triangle indices through the vertex and fragment
        programs, GL rasterizing, into RGBA32F colour targets cleared to 0 and a 32-bit
        float depth buffer cleared to 1, with the pass's pipeline state (depth test "less"
        or none, depth write, cull none/back/front with counter-clockwise front faces).
        sg_model_view_proj is `view_proj` (row-major numpy, clip = M @ p)."""
        with self.ctx:
            return self._draw_mesh(vertex_source, fragment_source, attributes, indices,
                                   uniforms, view_proj, outputs, size, pipeline)

    def _draw_mesh(self, vertex_source, fragment_source, attributes, indices, uniforms,
                   view_proj, outputs, size, pipeline):
        import moderngl
        ctx, (w, h) = self.ctx, size
        key = (vertex_source, fragment_source)
        prog = self._programs.get(key)
        if prog is None:
            try:
                prog = ctx.program(vertex_shader=vertex_source, fragment_shader=fragment_source)
            except Exception as e:
                raise CompileError(str(e))
            self._programs[key] = prog
        made = []
        try:
            layout = []
            for name, arr in attributes.items():
                if name in prog:
                    buf = ctx.buffer(np.ascontiguousarray(arr, np.float32).tobytes())
                    made.append(buf)
                    layout.append((buf, "4f", name))
            ibo = ctx.buffer(np.ascontiguousarray(indices, np.uint32).tobytes())
            made.append(ibo)
            for name, (typ, value) in uniforms.items():
                if name in prog:
                    prog[name].value = tuple(value) if isinstance(value, (list, tuple)) else value
            if "sg_size" in prog:
                prog["sg_size"].value = (w, h)
            if "sg_grid" in prog:        # the vertex buffers' grid (W, H)
                first = next(iter(attributes.values()))
                prog["sg_grid"].value = (first.shape[1], first.shape[0])
            prog["sg_model_view_proj"].value = tuple(np.asarray(view_proj, np.float32).T.ravel())
            colors = [ctx.texture((w, h), 4, dtype="f4") for _ in outputs]
            depth = ctx.depth_texture((w, h))
            made += colors + [depth]
            fbo = ctx.framebuffer(color_attachments=colors, depth_attachment=depth)
            made.append(fbo)
            fbo.use()
            ctx.viewport = (0, 0, w, h)
            fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
            flags = 0
            if pipeline.get("depth_test", "none") != "none":
                flags |= moderngl.DEPTH_TEST
                ctx.depth_func = {"less": "<", "less_equal": "<="}[pipeline["depth_test"]]
            cull = pipeline.get("cull", "none")
            if cull != "none":
                flags |= moderngl.CULL_FACE
                ctx.front_face = "ccw"
                ctx.cull_face = cull
            ctx.enable_only(flags)
            fbo.depth_mask = bool(pipeline.get("depth_write", True))
            vao = ctx.vertex_array(prog, layout, index_buffer=ibo, index_element_size=4)
            made.append(vao)
            vao.render(moderngl.TRIANGLES, vertices=int(np.size(indices)))
            out = {name: np.frombuffer(fbo.read(components=4, dtype="f4", attachment=i),
                                       np.float32).reshape(h, w, 4).copy()
                   for i, name in enumerate(outputs)}
            ctx.enable_only(0)
            return out
        finally:
            for x in made:
                x.release()

    def _fragment(self, prog, req: RunRequest) -> dict[str, np.ndarray]:
        import moderngl
        ctx, (w, h) = self.ctx, req.size
        colors = [ctx.texture((w, h), 4, dtype="f4") for _ in req.outputs]
        fbo = ctx.framebuffer(color_attachments=colors)
        try:
            fbo.use()
            ctx.viewport = (0, 0, w, h)
            fbo.clear(0.0, 0.0, 0.0, 0.0)
            vao = ctx.vertex_array(prog, [])
            vao.render(moderngl.TRIANGLES, vertices=3)
            out = {name: np.frombuffer(fbo.read(components=4, dtype="f4", attachment=i),
                                       np.float32).reshape(h, w, 4).copy()
                   for i, name in enumerate(req.outputs)}
            vao.release()
        finally:
            fbo.release()
            for t in colors:
                t.release()
        return out

    def _compute(self, prog, req: RunRequest, local) -> dict[str, np.ndarray]:
        ctx, (w, h) = self.ctx, req.size
        zeros = np.zeros((h, w, 4), np.float32).tobytes()
        images = []
        try:
            for i, name in enumerate(req.outputs):
                img = ctx.texture((w, h), 4, zeros, dtype="f4")
                images.append(img)
                uniform = _image_uniform(prog, name)
                img.bind_to_image(i, read=False, write=True)
                prog[uniform].value = i
            prog.run(-(-w // local[0]), -(-h // local[1]), 1)
            ctx.memory_barrier()
            return {name: np.frombuffer(img.read(), np.float32).reshape(h, w, 4).copy()
                    for name, img in zip(req.outputs, images)}
        finally:
            for img in images:
                img.release()
