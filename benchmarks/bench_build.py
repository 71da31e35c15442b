"""How fast `shadergen build` is, beside MaterialX's GLSL generator (issue #14), in one run:

- cold process: a fresh process generating the showcase (shadergen: a fresh build cache, so
  nothing is reused; also with the compile caches warm, every program still rendered) and
  MaterialX generating standard_surface in GLSL; output lines per second and their ratio;
- warm generation per 1,000 output lines, in one process, for both (cpu time: the machine
  may be shared);
- interpreter start-up, a no-op rebuild of the showcase, and one changed material among
  1,000 (a library of imported files, and one file);
- 1,000 and 10,000 materials: build time and peak memory (RSS of the process);
- shared programs: the files and bytes of the showcase and frame packs against their uses;
- -j 1 against -j 2 on 1,000 materials (and that the packs are byte-identical);
- prelude pruning (shadergen/prune.py): the showcase's generated lines, and the time
  glslangValidator takes over its GLSL programs and PoCL over its OpenCL programs (its
  kernel cache off), with the preludes whole and pruned.

    python benchmarks/bench_build.py [--runs 5] [--quick]

--quick skips the 10,000-material build. MaterialX is an optional dependency of the
benchmark only (`pip install 'shadergen[bench]'`, MaterialX 1.39.5 from PyPI); without it
the MaterialX rows say so. Every figure is the median of --runs runs (the 1,000/10,000
builds: of --big-runs), wall seconds; cpu seconds (user + system of the child) beside where
the machine is shared, as wall then includes waiting for a core.
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHOWCASE = ROOT / "examples" / "showcase.sg"
SHADERGEN = [sys.executable, "-c", "from shadergen.quick import main; main()"]

MATERIALX_COLD = r"""
import sys, time
import MaterialX as mx
from MaterialX import PyMaterialXGenShader as mxs, PyMaterialXGenGlsl as mxg
search = mx.getDefaultDataSearchPath()
lib = mx.createDocument()
mx.loadLibraries(mx.getDefaultDataLibraryFolders(), search, lib)
doc = mx.createDocument()
doc.importLibrary(lib)
node = doc.addNode("standard_surface", "SR_default", "surfaceshader")
doc.addMaterialNode("M_default", node)
gen = mxg.GlslShaderGenerator.create()
def generate():
    ctx = mxs.GenContext(gen)
    ctx.registerSourceCodeSearchPath(search)
    shader = gen.generate("SR_default", node, ctx)
    return sum(shader.getSourceCode(s).count("\n") for s in (mxs.VERTEX_STAGE, mxs.PIXEL_STAGE))
lines = generate()
if len(sys.argv) > 1:                     # warm: n more generations in this process (cpu s)
    t = time.process_time()
    for _ in range(int(sys.argv[1])):
        generate()
    print(lines, (time.process_time() - t) / int(sys.argv[1]))
else:
    print(lines)
"""


def run(cmd, env=None, cwd=None) -> tuple[float, float, float, str]:
    """(wall s, cpu s, peak RSS MiB, stdout) of one child process (os.wait4's own figures
    for that child)."""
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        t = time.perf_counter()
        p = subprocess.Popen(cmd, env=env, cwd=cwd, stdout=out, stderr=err, text=True)
        _, status, ru = os.wait4(p.pid, 0)
        wall = time.perf_counter() - t
        p.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0), err.seek(0)
        if p.returncode != 0:
            raise SystemExit(f"{' '.join(map(str, cmd))} failed ({p.returncode}):\n"
                             f"{err.read()[-2000:]}")
        return wall, ru.ru_utime + ru.ru_stime, ru.ru_maxrss / 1024, out.read()


def median(xs) -> float:
    return statistics.median(xs)


def env_with(cache: Path) -> dict:
    env = dict(os.environ, SHADERGEN_CACHE_DIR=str(cache))
    env.pop("PYTHONDONTWRITEBYTECODE", None)     # a normal install has .pyc files
    return env


def pack_lines(folder: Path) -> int:
    """Lines of the generated sources (not the manifest, compiled SPIR-V or vertex data)."""
    return sum(p.read_text().count("\n") for p in folder.rglob("*")
               if p.is_file() and p.name != "manifest.json" and p.suffix not in (".spv", ".f32"))


def materialx_available() -> str | None:
    try:
        import MaterialX
        return MaterialX.getVersionString()
    except ImportError:
        return None


def row(name: str, value: str, note: str = "") -> None:
    print(f"| {name} | {value} | {note} |")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--big-runs", type=int, default=1)
    ap.add_argument("--quick", action="store_true", help="skip the 10,000-material build")
    args = ap.parse_args()
    from shadergen.synthetic import many_material_files, many_materials
    work = Path(tempfile.mkdtemp(prefix="bench-build-"))
    n = args.runs
    print(f"bench_build: {os.cpu_count()} cores, python {sys.version.split()[0]}, "
          f"median of {n} runs (wall s; cpu s of the process)\n")
    print("| figure | value | notes |\n|---|---|---|")

    # interpreter start-up: the floor of every process figure below
    py = [run([sys.executable, "-c", "pass"]) for _ in range(n)]
    row("python -c pass", f"{median(r[0] for r in py):.3f} s", f"cpu {median(r[1] for r in py):.3f} s")

    # cold process, showcase
    cold, warmcaches = [], []
    for i in range(n):
        cold.append(run(SHADERGEN + ["build", str(SHOWCASE), "-o", str(work / f"c{i}"), "-q"],
                        env_with(work / f"cache-cold-{i}")))
        warmcaches.append(run(SHADERGEN + ["build", str(SHOWCASE), "-o",
                                           str(work / f"w{i}"), "-q"], env_with(work / "cache")))
    lines = pack_lines(work / "c0")
    sg_cold = median(r[0] for r in cold)
    sg_warmcache = median(r[0] for r in warmcaches)
    row("shadergen cold process, showcase", f"{sg_cold:.3f} s",
        f"{lines} lines, {lines / sg_cold:,.0f} lines/s; no build cache at all")
    row("shadergen cold process, compile caches warm", f"{sg_warmcache:.3f} s",
        f"every program rendered; {lines / sg_warmcache:,.0f} lines/s")

    mx_version = materialx_available()
    mx_cold = mx_lines = mx_warm = None
    if mx_version:
        rs = [run([sys.executable, "-c", MATERIALX_COLD]) for _ in range(n)]
        mx_cold, mx_lines = median(r[0] for r in rs), int(rs[0][3].split()[0])
        row(f"MaterialX {mx_version} cold process, standard_surface GLSL", f"{mx_cold:.3f} s",
            f"{mx_lines} lines, {mx_lines / mx_cold:,.0f} lines/s")
        row("cold lines/s, shadergen / MaterialX",
            f"{(lines / sg_cold) / (mx_lines / mx_cold):.2f}x",
            f"compile caches warm: {(lines / sg_warmcache) / (mx_lines / mx_cold):.2f}x")
    else:
        row("MaterialX", "not installed", "pip install 'shadergen[bench]' (materialx==1.39.5)")

    # warm generation, in one process
    sg_warm = warm_shadergen() * 1000              # seconds per 1,000 lines
    row("shadergen warm generation per 1,000 lines", f"{sg_warm * 1000:.2f} ms",
        "cpu; showcase, every variant rendered again in one process")
    if mx_version:
        out = run([sys.executable, "-c", MATERIALX_COLD, "20"])[3].split()
        mx_warm = float(out[1]) / int(out[0]) * 1000
        row("MaterialX warm generation per 1,000 lines", f"{mx_warm * 1000:.2f} ms",
            "cpu; standard_surface, 20 generations in one process")
        row("warm per line, shadergen / MaterialX time", f"{sg_warm / mx_warm:.2f}x",
            "below 1: shadergen faster")

    # no-op rebuild
    env = env_with(work / "cache")
    build = SHADERGEN + ["build", str(SHOWCASE), "-o", str(work / "noop"), "-q"]
    run(build, env)
    os.utime(work / "noop" / "manifest.json")
    time.sleep(0.2)                       # past the racy window of the first build
    run(build, env)
    noop = [run(build, env) for _ in range(n)]
    row("no-op rebuild, showcase", f"{median(r[0] for r in noop):.3f} s",
        f"cpu {median(r[1] for r in noop):.3f} s; subtract python -c pass for the build's own")

    # one changed material among 1,000
    lib = work / "lib1k"
    scene = many_material_files(lib, 1000)
    run(SHADERGEN + ["build", str(scene), "-o", str(work / "lib-pack"), "-q"], env)
    one = []
    for i in range(n):
        many_material_files(lib, 1000, bump=100 + i)
        one.append(run(SHADERGEN + ["build", str(scene), "-o", str(work / "lib-pack"), "-q"],
                       env))
    row("one material changed among 1,000 (200 imported files)",
        f"{median(r[0] for r in one):.3f} s", f"cpu {median(r[1] for r in one):.3f} s")
    single = work / "single.sg"
    single.write_text(many_materials(1000))
    run(SHADERGEN + ["build", str(single), "-o", str(work / "single-pack"), "-q"], env)
    one = []
    for i in range(n):
        single.write_text(many_materials(1000, bump=100 + i))
        one.append(run(SHADERGEN + ["build", str(single), "-o", str(work / "single-pack"),
                                    "-q"], env))
    row("one material changed among 1,000 (one 150 kB file)",
        f"{median(r[0] for r in one):.3f} s", f"cpu {median(r[1] for r in one):.3f} s; "
        "the whole file is parsed again")

    # -j 1 vs -j 2, 1,000 materials, nothing cached but the compile caches
    js = {}
    for j in (1, 2):
        rs = [run(SHADERGEN + ["build", str(single), "-o", str(work / f"j{j}-{i}"), "-q",
                               "-j", str(j)], env_with(work / f"cache-j{j}-{i}"))
              for i in range(args.big_runs)]
        js[j] = rs
    same = dir_bytes(work / "j1-0") == dir_bytes(work / "j2-0")
    row("1,000 materials, -j 1", f"{median(r[0] for r in js[1]):.3f} s",
        f"cpu {median(r[1] for r in js[1]):.3f} s")
    row("1,000 materials, -j 2", f"{median(r[0] for r in js[2]):.3f} s",
        f"{median(r[0] for r in js[1]) / median(r[0] for r in js[2]):.2f}x of -j 1; "
        f"packs byte-identical: {same}")

    # 1,000 and 10,000 materials: build time and peak memory (a fresh cache: all rendered).
    # As a library of 50 materials a file: 10,000 in one file is past the checker's limits
    # of one file (dsl.parser.MAX_TOKENS), and 256 imports its limit of files.
    for count in ((1000,) if args.quick else (1000, 10000)):
        f = many_material_files(work / f"m{count}", count, per_file=50)
        rs = [run(SHADERGEN + ["build", str(f), "-o", str(work / f"big{count}-{i}"), "-q"],
                  env_with(work / f"cache-big{count}-{i}")) for i in range(args.big_runs)]
        variants = count * 3
        row(f"{count:,} materials build ({variants:,} variants, "
            f"{pack_lines(work / f'big{count}-0'):,} lines)",
            f"{median(r[0] for r in rs):.2f} s",
            f"cpu {median(r[1] for r in rs):.2f} s; peak RSS {max(r[2] for r in rs):.0f} MiB")
        rebuild = run(SHADERGEN + ["build", str(f), "-o", str(work / f"big{count}-0"), "-q"],
                      env_with(work / f"cache-big{count}-0"))
        row(f"{count:,} materials no-op rebuild", f"{rebuild[0]:.3f} s", "")
    if args.quick:
        row("10,000 materials", "skipped", "--quick")
    sharing_figures(work)
    prune_figures(work, n)
    import shutil
    shutil.rmtree(work, ignore_errors=True)
    return 0


def sharing_figures(work: Path) -> None:
    """Programs shared between uses (docs/pack.md, "One file per program"): the manifest's
    uses against the files and bytes the showcase and frame packs hold."""
    import json
    for name in ("showcase", "frame"):
        pack = work / f"share-{name}"
        run(SHADERGEN + ["build", str(ROOT / "examples" / f"{name}.sg"), "-o", str(pack),
                         "-q"], env_with(work / "cache"))
        uses = json.loads((pack / "manifest.json").read_text())["variants"]
        files = [p for p in pack.rglob("*") if p.is_file() and p.name != "manifest.json"]
        row(f"{name} pack: programs (sources and SPIR-V) for its uses",
            f"{len(files)} files, {sum(p.stat().st_size for p in files):,} B",
            f"{len(uses)} uses in the manifest name {len({u['file'] for u in uses})} "
            f"source files")


PRUNE_SWITCH = r"""
import sys
from shadergen.dsl import check_file
from shadergen.pack import build_pack, write_pack
from shadergen.plan import make_plan
from shadergen.target import targets
for t in targets().values():
    if sys.argv[2] == "whole":
        t.options.pop("prune_prelude", None)
write_pack(build_pack(make_plan(check_file(sys.argv[1]).scene(None))), sys.argv[3])
"""

POCL_BUILD = r"""
import sys, time
from pathlib import Path
import pyopencl as cl
from shadergen.runners import get_runner
runner = get_runner("opencl")
total = 0.0
for f in sorted(Path(sys.argv[1]).rglob("*.cl")):
    t = time.perf_counter()
    cl.Program(runner.ctx, f.read_text()).build(options=["-cl-std=CL1.2"])
    total += time.perf_counter() - t
print(total)
"""


def prune_figures(work: Path, n: int) -> None:
    """Lines and compile times of the showcase pack, preludes whole and pruned."""
    import shutil
    glslang = shutil.which("glslangValidator")
    for form in ("whole", "pruned"):
        pack = work / f"prune-{form}"
        run([sys.executable, "-c", PRUNE_SWITCH, str(SHOWCASE), form, str(pack)],
            env_with(work / "cache"))
        glsl = sorted(p for p in pack.rglob("*") if p.suffix in (".frag", ".comp") and
                      ".vk." not in p.name)      # Vulkan GLSL is compiled by the build itself
        note = f"{len(glsl)} GLSL, {len(list(pack.rglob('*.cl')))} OpenCL programs"
        row(f"showcase lines, preludes {form}", f"{pack_lines(pack):,}", note)
        if glslang:
            times = []
            for _ in range(max(1, n // 2)):
                t = time.perf_counter()
                for f in glsl:
                    subprocess.run([glslang, str(f)], capture_output=True, check=False)
                times.append(time.perf_counter() - t)
            row(f"glslangValidator over them, preludes {form}", f"{median(times):.2f} s",
                "one process per program")
        else:
            row("glslangValidator", "not installed", "")
        env = dict(env_with(work / "cache"), POCL_KERNEL_CACHE="0")
        try:
            rs = [float(run([sys.executable, "-c", POCL_BUILD, str(pack)], env)[3])
                  for _ in range(max(1, n // 2))]
            row(f"PoCL program builds, preludes {form}", f"{median(rs):.2f} s",
                "POCL_KERNEL_CACHE=0, one process")
        except SystemExit as e:
            row("PoCL", "unavailable", str(e).splitlines()[0][:80])


def dir_bytes(folder: Path) -> dict[str, bytes]:
    return {p.relative_to(folder).as_posix(): p.read_bytes()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def warm_shadergen(rounds: int = 3) -> float:
    """Cpu seconds per output line, rendering the showcase's variants again in a warm
    process."""
    from shadergen.dsl import check_file
    from shadergen.plan import make_plan
    from shadergen.render import render_variant
    plan = make_plan(check_file(str(SHOWCASE)).scene(None))
    lines = sum(render_variant(v).count("\n") for v in plan.variants)   # warms everything
    times = []
    for _ in range(rounds):
        t = time.process_time()           # cpu, as MaterialX's: the machine may be shared
        for v in plan.variants:
            render_variant(v)
        times.append(time.process_time() - t)
    return median(times) / lines


if __name__ == "__main__":
    sys.exit(main())
