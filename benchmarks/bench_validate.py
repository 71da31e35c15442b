"""How long validating the whole catalogue takes: every technique on every backend at the
default size (the issue's target: under two minutes on a 2-core machine).

One pack holds every technique of the catalogue with its default parameters, for each
backend; validate_pack runs it twice in one process: "cold" includes building every program
(PoCL compiles each kernel, llvmpipe each shader), "warm" reuses them (what a second scene
using the same variants costs). Also printed: where the cold time goes, per technique.

    python benchmarks/bench_validate.py [--size 128x128] [--backend glsl --backend opencl]
                                        [--report DIR] [--no-disk-caches]

Mesa and PoCL keep compiled programs in disk caches across processes; --no-disk-caches turns
both off (MESA_SHADER_CACHE_DISABLE, POCL_KERNEL_CACHE=0) for a first-run-on-a-fresh-machine
figure.

Also runs `shadergen validate` on each bundled example scene in a fresh process (start-up,
import and context creation included), which is what a user waits for.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

from shadergen.catalog import techniques
from shadergen.ir import DEFAULT_RESOLUTION, ParamValue
from shadergen.pack import Pack, PackEntry
from shadergen.plan import Variant
from shadergen.render import render_variant
from shadergen.runners import BackendUnavailable, get_runner
from shadergen.target import targets
from shadergen.validate import validate_pack

ROOT = Path(__file__).resolve().parents[1]


def catalogue_pack(backends: list[str], size) -> Pack:
    entries = []
    for t in techniques().values():
        params = {n: ParamValue(n, p.type, p.default, p.uniform) for n, p in t.params.items()}
        for b in backends:
            v = Variant(t.name, t.slot, t, targets()[b], params)
            entries.append(PackEntry(v, render_variant(v)))
    return Pack("catalogue", size, entries)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", default="x".join(map(str, DEFAULT_RESOLUTION)))
    ap.add_argument("--backend", action="append", help="default: glsl and opencl")
    ap.add_argument("--report", help="also write the report of the cold run here")
    ap.add_argument("--no-examples", action="store_true", help="skip the CLI runs")
    ap.add_argument("--no-disk-caches", action="store_true",
                    help="disable Mesa's and PoCL's on-disk program caches")
    args = ap.parse_args()
    if args.no_disk_caches:     # read by the drivers when the runners start, below
        os.environ.update(MESA_SHADER_CACHE_DISABLE="true", POCL_KERNEL_CACHE="0")
    size = tuple(int(x) for x in args.size.lower().split("x"))
    backends = args.backend or sorted(targets())
    for b in backends:
        try:
            print(f"{b}: {get_runner(targets()[b].runner).describe()}")
        except BackendUnavailable as e:
            print(f"{b}: unavailable ({e}): its cases will be skipped")
    print(f"cpu cores: {os.cpu_count()}; size {size[0]}x{size[1]}; "
          f"{len(techniques())} techniques x {len(backends)} backends; disk caches "
          f"{'off' if args.no_disk_caches else 'on'}")

    t0 = time.perf_counter()
    pack = catalogue_pack(backends, size)
    t_render = time.perf_counter() - t0
    t0 = time.perf_counter()
    cold = validate_pack(pack, size)
    t_cold = time.perf_counter() - t0
    t0 = time.perf_counter()
    warm = validate_pack(pack, size)
    t_warm = time.perf_counter() - t0

    print(f"\n{'technique':30s} {'category':18s} " + " ".join(f"{b:>8s}" for b in backends)
          + "  status")
    for c in cold.cases:
        times = {b.target: b.seconds for b in c.backends}
        print(f"{c.technique:30s} {c.category:18s} "
              + " ".join(f"{times.get(b, 0):7.2f}s" for b in backends)
              + f"  {'ok' if c.ok else 'FAIL'}")
    run = {b: sum(x.seconds for c in cold.cases for x in c.backends if x.target == b)
           for b in backends}
    print(f"\nrender (generate sources): {t_render:6.2f} s")
    print(f"validate, cold:            {t_cold:6.2f} s  (backend time: "
          + ", ".join(f"{b} {s:.2f} s" for b, s in run.items())
          + f"; inputs + references + metrics: {t_cold - sum(run.values()):.2f} s)")
    print(f"validate, warm:            {t_warm:6.2f} s")
    print(f"all cases ok: {cold.ok and warm.ok} ({len(cold.failures)} failure(s))")
    for line in cold.failures:
        print(f"  FAILED: {line}")
    if args.report:
        from shadergen.report import write_report
        t0 = time.perf_counter()
        page = write_report(cold, args.report)
        print(f"report: {page} ({time.perf_counter() - t0:.2f} s)")

    if not args.no_examples:
        print("\nshadergen validate <example> in a fresh process:")
        total = 0.0
        for scene in sorted((ROOT / "examples").glob("*.sg")):
            t0 = time.perf_counter()
            r = subprocess.run([sys.executable, "-m", "shadergen", "validate", str(scene)],
                               capture_output=True, text=True, cwd=ROOT)
            dt = time.perf_counter() - t0
            total += dt
            print(f"  {scene.name:28s} {dt:6.2f} s  exit {r.returncode}")
        print(f"  all examples:                {total:6.2f} s")
    return 0 if cold.ok else 1


if __name__ == "__main__":
    sys.exit(main())
