"""Build every OpenCL kernel of a built pack on one platform and print each compiler log:
what a vendor's compiler says about the generated C, with and without -Werror.

    python benchmarks/nvidia/cl_build_logs.py out/showcase [PLATFORM-SUBSTRING]
"""
import sys
from pathlib import Path

import pyopencl as cl


def main(pack: str, platform: str = "nvidia") -> int:
    plat = next(p for p in cl.get_platforms() if platform.lower() in p.name.lower())
    dev = plat.get_devices()[0]
    ctx = cl.Context([dev])
    print(f"platform {plat.name} {plat.version}; device {dev.name}; driver {dev.driver_version}")
    failed = 0
    for path in sorted(Path(pack).rglob("*.cl")):
        src = path.read_text()
        for opts in (["-cl-std=CL1.2", "-Werror"], ["-cl-std=CL1.2"]):
            prog = cl.Program(ctx, src)
            try:
                prog.build(options=opts)
                log = prog.get_build_info(dev, cl.program_build_info.LOG).strip()
                status = "ok"
            except cl.RuntimeError:
                log = prog.get_build_info(dev, cl.program_build_info.LOG).strip()
                status = "FAILED"
                failed += 1
            print(f"== {path.relative_to(pack)} {' '.join(opts)}: {status}")
            if log:
                print("\n".join(log.splitlines()[:25]))
    print(f"{failed} failed builds")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
