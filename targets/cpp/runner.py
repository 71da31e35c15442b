"""C++17 headers on the CPU: a small driver that includes the header, compiled with the
machine's C++ compiler (compiler.py: $CXX, else c++, g++, clang++).

The runner of the cpp target (target.toml `runner = "cpp"`). It gets the request every other
runner gets and follows the same conventions: inputs are (H, W, 4) float32 textures read with
clamp to edge, row 0 = pixel y 0; uniforms by name; outputs RGBA float32, cleared to 0. The
driver reads the textures and uniforms from a binary file, calls the header's `image()` over
the (width, height) image and writes the outputs back (raw float32). Compiled binaries are
cached by the hash of what they are built from (compiler, options, driver, header), in
$SHADERGEN_CPP_CACHE or <tmp>/shadergen-cpp-<uid>, so a repeated run costs only its execution.
"""
from __future__ import annotations

import hashlib
import os
import platform
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from shadergen.runners.base import (PROBE_N, BackendUnavailable, CompileError, Runner,
                                    RunRequest, with_defines)
from shadergen.targets.cpp.compiler import NoCompiler, compile_files, find

_VECTOR = {"vec2": 2, "vec3": 3, "vec4": 4, "color": 3}
_DRIVER = """// shadergen cpp runner driver: inputs from argv[1], outputs to argv[2] (raw float32)
#include <cstdio>
#include <cstdlib>
#include <vector>
#include "variant.hpp"

namespace v = sg::{ns};

template <typename T> static void get(std::FILE* f, T* x, std::size_t n) {{
    if (std::fread(x, sizeof(T), n, f) != n) {{ std::fprintf(stderr, "short input\\n"); std::exit(2); }}
}}

int main(int argc, char** argv) {{
    if (argc != 3) return 2;
    std::FILE* in = std::fopen(argv[1], "rb");
    if (!in) return 2;
    int size[2];
    get(in, size, 2);
    const int width = size[0], height = size[1];
{textures}
    v::Uniforms u{{}};
{uniforms}
    std::fclose(in);
    std::vector<v::Outputs> out(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
    v::image({texture_args}u, width, height, out.data());
    std::FILE* o = std::fopen(argv[2], "wb");
    if (!o) return 2;
{outputs}
    return std::fclose(o) == 0 ? 0 : 2;
}}
"""


def _cache_dir() -> Path:
    d = os.environ.get("SHADERGEN_CPP_CACHE") or os.path.join(
        tempfile.gettempdir(), f"shadergen-cpp-{os.getuid() if hasattr(os, 'getuid') else 0}")
    Path(d).mkdir(parents=True, exist_ok=True)
    return Path(d)


def driver_source(req: RunRequest) -> str:
    """The driver .cpp for `req`: textures and uniforms read in the request's order."""
    ns = req.entry[3:] if req.entry.startswith("sg_") else req.entry
    tex = []
    for i, name in enumerate(req.textures):
        tex.append(f"    int tsize{i}[2];\n    get(in, tsize{i}, 2);\n"
                   f"    std::vector<float> tdata{i}(static_cast<std::size_t>(tsize{i}[0]) * "
                   f"static_cast<std::size_t>(tsize{i}[1]) * 4);\n"
                   f"    get(in, tdata{i}.data(), tdata{i}.size());\n"
                   f"    const sg::texture2d t{i}{{tdata{i}.data(), tsize{i}[0], tsize{i}[1]}};")
    uni = []
    for name, (type_, _) in req.uniforms.items():
        if type_ in _VECTOR:
            n = _VECTOR[type_]
            uni.append(f"    {{ float c[{n}]; get(in, c, {n}); "
                       f"for (int k = 0; k < {n}; ++k) u.{name}[k] = c[k]; }}")
        elif type_ == "float":
            uni.append(f"    get(in, &u.{name}, 1);")
        elif type_ in ("int", "bool"):
            uni.append(f"    {{ int c; get(in, &c, 1); u.{name} = "
                       f"{'c != 0' if type_ == 'bool' else 'c'}; }}")
        else:
            raise CompileError(f"uniform {name}: type {type_} has no C++ form")
    outs = [f"    for (const v::Outputs& p : out) std::fwrite(&p.{o}.x, sizeof(float), 4, o);"
            for o in req.outputs]
    return _DRIVER.format(ns=ns, textures="\n".join(tex), uniforms="\n".join(uni),
                          texture_args="".join(f"t{i}, " for i in range(len(req.textures))),
                          outputs="\n".join(outs))


def input_bytes(req: RunRequest) -> bytes:
    """What the driver reads: the size, each texture (w, h, texels), each uniform."""
    parts = [np.array(req.size, np.int32).tobytes()]
    for name, a in req.textures.items():
        a = np.ascontiguousarray(a, np.float32)
        if a.ndim != 3 or a.shape[2] != 4:
            raise ValueError(f"texture {name}: shape {a.shape}, expected (H, W, 4)")
        parts += [np.array([a.shape[1], a.shape[0]], np.int32).tobytes(), a.tobytes()]
    for name, (type_, value) in req.uniforms.items():
        if type_ in ("int", "bool"):
            parts.append(np.array([int(value)], np.int32).tobytes())
        else:
            parts.append(np.asarray(value, np.float32).reshape(-1).tobytes())
    return b"".join(parts)


class CppRunner(Runner):
    name = "cpp"

    def __init__(self, device: str | None = None):
        from shadergen.target import targets
        self.target = targets()["cpp"]
        if device:
            raise BackendUnavailable(f"the cpp backend runs on this CPU; device {device!r} "
                                     f"cannot be chosen")
        try:
            self.cmd, self.version = find(tuple(self.target.options["compilers"]))
        except NoCompiler as e:
            raise BackendUnavailable(str(e))
        self._binaries: dict[str, Path] = {}

    def describe(self) -> str:
        return f"{self.version} on {platform.machine() or 'this CPU'}"

    def binary(self, header: str, driver: str, options: list[str]) -> Path:
        """The compiled driver for `header` (cached by the hash of everything it is built
        from); raises CompileError with the compiler's log."""
        key = hashlib.sha256("\0".join([*self.cmd, self.version, *options, driver, header])
                             .encode()).hexdigest()[:32]
        if key in self._binaries:
            return self._binaries[key]
        exe = _cache_dir() / f"driver-{key}"
        if not exe.is_file():
            files = {"variant.hpp": header, "driver.cpp": driver}
            tmp = exe.with_name(f"{exe.name}.{os.getpid()}.tmp")
            ok, log = compile_files(self.cmd, files, [*options, "driver.cpp", "-o", str(tmp)])
            if not ok:
                tmp.unlink(missing_ok=True)
                raise CompileError(log or "the C++ compiler failed without a message")
            os.replace(tmp, exe)            # atomic: parallel runs may build the same one
        self._binaries[key] = exe
        return exe

    def run(self, req: RunRequest) -> dict[str, np.ndarray]:
        options = req.options or list(self.target.options.get("build_options", []))
        exe = self.binary(with_defines(req.source, req.defines), driver_source(req), options)
        w, h = req.size
        with tempfile.TemporaryDirectory(prefix="shadergen-cpp-run-") as d:
            src, dst = Path(d, "in.bin"), Path(d, "out.bin")
            src.write_bytes(input_bytes(req))
            r = subprocess.run([str(exe), str(src), str(dst)], capture_output=True, text=True,
                               timeout=600)
            if r.returncode != 0:
                raise RuntimeError(f"the driver exited with {r.returncode}: "
                                   f"{(r.stderr or r.stdout).strip()[:500]}")
            data = np.fromfile(dst, np.float32)
        n = w * h * 4
        if data.size != n * len(req.outputs):
            raise RuntimeError(f"the driver wrote {data.size} floats, expected "
                               f"{n * len(req.outputs)}")
        return {o: data[i * n:(i + 1) * n].reshape(h, w, 4).copy()
                for i, o in enumerate(req.outputs)}

    def filter_weights(self) -> np.ndarray:
        """sample_linear between two texels (0 and 1) at probe_fractions(): the prelude's
        float32 weights (the CPU has no filtering hardware)."""
        from shadergen.render import render_source
        body = ("float f = (float(sg_pixel.x) + 0.37) / " + f"{PROBE_N}.0;\n"
                "sg_out_r = sample_linear(t, vec2((0.5 + f) * 0.5, 0.5));")
        src = render_source(self.target, body, "sg_probe", textures=["t"], outputs=["r"])
        tex = np.zeros((1, 2, 4), np.float32)
        tex[0, 1] = 1.0
        out = self.run(RunRequest(src, "sg_probe", (PROBE_N, 1), {"t": tex},
                                  filters={"t": "linear"}, outputs=["r"]))
        return out["r"][0, :, 0]
