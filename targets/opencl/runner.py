"""OpenCL C kernels through pyopencl (PoCL from PyPI by default).

The runner of the opencl target (target.toml `runner = "opencl"`).

Device: the spec ``"[platform][:index]"`` (shadergen.runners.base), else SHADERGEN_CL_PLATFORM (a
case-insensitive substring of the platform name; default PoCL, "Portable Computing Language",
else the first platform) and SHADERGEN_CL_DEVICE (a device index on it). "pocl" is accepted
as a short name for PoCL.

Conventions match the GLSL runner: inputs are RGBA float32 images (clamp to edge; the
kernel's samplers choose nearest/linear), outputs are float4 buffers cleared to 0, row 0 =
pixel y 0; the kernel runs over a (width, height) global range.
"""
from __future__ import annotations

import os
import time

import numpy as np

from shadergen.runners.base import (PROBE_N, BackendUnavailable, CompileError, PassTimes,
                                    copy_texels,
                                    Runner, RunRequest, env_index, parse_device, stored,
                                    wall_vertex_times)

# The linear-filter probe (Runner.filter_weights), as the glsl runner's.
_PROBE = f"""__constant sampler_t s = CLK_NORMALIZED_COORDS_TRUE | CLK_ADDRESS_CLAMP_TO_EDGE |
                          CLK_FILTER_LINEAR;
kernel void probe(read_only image2d_t t, global float *o) {{
    int i = get_global_id(0);
    float f = ((float)i + 0.37f) / {PROBE_N}.0f;
    o[i] = read_imagef(t, s, (float2)((0.5f + f) * 0.5f, 0.5f)).x;
}}
"""
_VECTOR = {"vec2": 2, "vec3": 3, "vec4": 4, "color": 3}
# The bandwidth probe (Runner.copy_request): texel in, texel out.
_COPY = """__constant sampler_t s = CLK_NORMALIZED_COORDS_FALSE | CLK_ADDRESS_CLAMP_TO_EDGE |
                          CLK_FILTER_NEAREST;
kernel void copy(read_only image2d_t t, global float4 *o, int2 size) {
    int x = get_global_id(0), y = get_global_id(1);
    o[y * size.x + x] = read_imagef(t, s, (int2)(x, y));
}
"""


def _empty_kernel(outputs: int) -> str:
    """A kernel writing 0 to `outputs` buffers over the same range: a dispatch's own cost."""
    args = "".join(f"global float4 *o{i}, " for i in range(outputs))
    body = "".join(f" o{i}[y * size.x + x] = (float4)(0.0f);" for i in range(outputs))
    return (f"kernel void sg_empty({args}int2 size) {{\n"
            f" int x = get_global_id(0), y = get_global_id(1);{body}\n}}\n")


class OpenCLRunner(Runner):
    name = "opencl"

    def __init__(self, device: str | None = None):
        try:
            import pyopencl as cl
        except ImportError as e:
            raise BackendUnavailable(f"pyopencl is not installed ({e})")
        self.cl = cl
        try:
            platforms = cl.get_platforms()
        except cl.Error as e:
            raise BackendUnavailable(f"no OpenCL platform: {e}")
        name, idx = parse_device(device)
        source = "--device" if name is not None else "SHADERGEN_CL_PLATFORM"
        asked = name is not None or "SHADERGEN_CL_PLATFORM" in os.environ
        want = (name if name is not None else
                os.environ.get("SHADERGEN_CL_PLATFORM", "portable computing language")).lower()
        if want == "pocl":
            want = "portable computing language"
        chosen = [p for p in platforms if want in p.name.lower()] or \
            ([] if asked else platforms[:1])
        if not chosen:
            raise BackendUnavailable(
                f"no OpenCL platform matches {source}={want!r}; have: "
                + ", ".join(p.name for p in platforms))
        devices = chosen[0].get_devices()
        if idx is None:
            idx = env_index("SHADERGEN_CL_DEVICE") or 0
        if not devices or idx >= len(devices):
            raise BackendUnavailable(f"OpenCL platform {chosen[0].name} has no device {idx}")
        self.device = devices[idx]
        if not self.device.image_support:
            raise BackendUnavailable(f"OpenCL device {self.device.name} lacks image support")
        self.ctx = cl.Context([self.device])
        self.queue = cl.CommandQueue(self.ctx)
        self._programs: dict[tuple[str, str], object] = {}

    def describe(self) -> str:
        return f"{self.device.platform.name} / {self.device.name}"

    def build(self, source: str, options: list[str]):
        key = (source, " ".join(options))
        prog = self._programs.get(key)
        if prog is None:
            prog = self.cl.Program(self.ctx, source)
            try:
                prog.build(options=options)
            except self.cl.RuntimeError as e:
                # pyopencl's message repeats the status; the compiler's own log says why
                log = prog.get_build_info(self.device, self.cl.program_build_info.LOG)
                raise CompileError((log or "").strip() or str(e))
            self._programs[key] = prog
        return prog

    stores_formats = True

    def _image(self, arr: np.ndarray, fmt: str):
        """A read-only RGBA image of `fmt` (CL_UNORM_INT8, CL_HALF_FLOAT, CL_FLOAT) holding
        `arr`, as an engine stores the texture."""
        return self.cl.image_from_array(self.ctx, stored(arr, fmt), num_channels=4, mode="r",
                                        norm_int=fmt == "unorm8")

    def filter_weights(self, fmt: str = "float32") -> np.ndarray:
        cl = self.cl
        texels = np.array([[[0, 0, 0, 1], [1, 1, 1, 1]]], np.float32)
        img = self._image(texels, fmt)
        buf = cl.Buffer(self.ctx, cl.mem_flags.WRITE_ONLY, PROBE_N * 4)
        cl.Kernel(self.build(_PROBE, []), "probe")(self.queue, (PROBE_N,), None, img, buf)
        out = np.empty(PROBE_N, np.float32)
        cl.enqueue_copy(self.queue, out, buf)
        self.queue.finish()
        return out

    @property
    def on_cpu(self) -> bool:
        return bool(self.device.type & self.cl.device_type.CPU)

    def copy_request(self, size: tuple[int, int]) -> RunRequest:
        return RunRequest(_COPY, "copy", size, {"t": copy_texels(size)}, outputs=["o"],
                          stage="kernel")

    def _args(self, req: RunRequest):
        cl, (w, h) = self.cl, req.size
        args = []
        for name, arr in req.textures.items():   # kernel argument order = declaration order
            args.append(self._image(arr, req.formats.get(name, "float32")))
        args += [self._arg(t, v) for t, v in req.uniforms.values()]
        bufs = [cl.Buffer(self.ctx, cl.mem_flags.READ_WRITE | cl.mem_flags.COPY_HOST_PTR,
                          hostbuf=np.zeros((h, w, 4), np.float32)) for _ in req.outputs]
        return args, bufs

    def time_pass(self, req: RunRequest, repeat: int, warmup: int = 2) -> PassTimes:
        if req.stage == "vert":
            return wall_vertex_times(self, req, repeat, warmup)
        cl, (w, h) = self.cl, req.size
        prog = self.build(req.source, req.options + [f"-D {d}" for d in req.defines])
        args, bufs = self._args(req)
        size = np.array([w, h], np.int32)
        kernel = cl.Kernel(prog, req.entry)
        kernel.set_args(*args, *bufs, size)
        empty = cl.Kernel(self.build(_empty_kernel(len(bufs)), []), "sg_empty")
        empty.set_args(*bufs, size)
        cpu = self.on_cpu
        queue = self.queue if cpu else cl.CommandQueue(
            self.ctx, properties=cl.command_queue_properties.PROFILING_ENABLE)

        def timed(k) -> float:
            if not cpu:
                ev = cl.enqueue_nd_range_kernel(queue, k, (w, h), None)
                ev.wait()
                return (ev.profile.end - ev.profile.start) * 1e-9
            t0 = time.perf_counter()
            cl.enqueue_nd_range_kernel(queue, k, (w, h), None)
            queue.finish()
            return time.perf_counter() - t0
        for _ in range(warmup):
            cl.enqueue_nd_range_kernel(queue, kernel, (w, h), None)
            cl.enqueue_nd_range_kernel(queue, empty, (w, h), None)
        queue.finish()
        samples, empties = [], []
        for _ in range(repeat):            # interleaved: a load change hits both alike
            samples.append(timed(kernel))
            if cpu:
                empties.append(timed(empty))
        return PassTimes(samples, empties, "wall-minus-empty" if cpu else "profiling-events")

    def _arg(self, typ: str, value):
        if typ in _VECTOR:
            v = np.zeros(4 if _VECTOR[typ] >= 3 else 2, np.float32)  # float3 is 16 bytes
            v[:_VECTOR[typ]] = value
            return v
        return np.int32(value) if typ in ("int", "bool") else np.float32(value)

    def run(self, req: RunRequest) -> dict[str, np.ndarray]:
        cl, (w, h) = self.cl, req.size
        prog = self.build(req.source, req.options + [f"-D {d}" for d in req.defines])
        if req.stage == "vert":
            return self._vertex(prog, req)
        args, bufs = self._args(req)
        args += bufs + [np.array([w, h], np.int32)]
        kernel = cl.Kernel(prog, req.entry)
        kernel(self.queue, (w, h), None, *args)
        return self._read_back(req.outputs, bufs, (w, h))

    def _read_back(self, outputs, bufs, size) -> dict[str, np.ndarray]:
        """Each output buffer as an (H, W, 4) float32 array, after the queue has finished."""
        w, h = size
        out = {}
        for name, buf in zip(outputs, bufs):
            host = np.empty((h, w, 4), np.float32)
            self.cl.enqueue_copy(self.queue, host, buf)
            out[name] = host
        self.queue.finish()
        return out

    def _vertex(self, prog, req: RunRequest) -> dict[str, np.ndarray]:
        """A geometry pass's vertex kernel (entry_vert.j2): every input a buffer of float4,
        one per vertex of the (H, W) grid in row order; one work item per vertex."""
        cl, (w, h) = self.cl, req.size
        flags = cl.mem_flags
        args = [cl.Buffer(self.ctx, flags.READ_ONLY | flags.COPY_HOST_PTR,
                          hostbuf=np.ascontiguousarray(a, np.float32))
                for a in req.textures.values()]
        args += [self._arg(t, v) for t, v in req.uniforms.values()]
        bufs = [cl.Buffer(self.ctx, flags.READ_WRITE | flags.COPY_HOST_PTR,
                          hostbuf=np.zeros((h, w, 4), np.float32)) for _ in req.outputs]
        cl.Kernel(prog, req.entry)(self.queue, (w * h,), None, *args, *bufs,
                                   np.array([w, h], np.int32))
        return self._read_back(req.outputs, bufs, (w, h))
