"""How long hostile and limit-sized inputs take (a benchmark, not a test: it prints figures).

    python benchmarks/bench_hardening.py             # the DSL cases of issue #15
    python benchmarks/bench_hardening.py --validate  # and validation, isolated vs in process

Each row: the case, its size, what shadergen answered (ok or the first diagnostic's code) and
the wall time of `check_source` (parse, imports, checker), best of --repeat. The cases are
those #15 measured (a 2 MB one-list file, 30 syntax errors at the end of 1.7 MB, nine 1.9 MB
imports) and the largest inputs inside the limits, of each shape.
"""
from __future__ import annotations

import argparse
import re
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from shadergen.dsl import check_source  # noqa: E402
from shadergen.dsl.parser import MAX_TOKENS, count_tokens  # noqa: E402
from shadergen.errors import ShadergenError  # noqa: E402

MATERIAL = re.search(r"material .*?\n}\n", (ROOT / "examples/skin.sg").read_text(), re.S).group()


def materials(n: int, prefix: str = "m") -> str:
    return "".join(MATERIAL.replace("material face", f"material {prefix}{i}", 1)
                   for i in range(n))


def up_to(text_of, limit: int) -> str:
    """The largest text_of(n) with at most `limit` tokens (bisection on n)."""
    lo, hi = 1, 1
    while count_tokens(text_of(hi), limit) <= limit:
        lo, hi = hi, hi * 2
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (mid, hi) if count_tokens(text_of(mid), limit) <= limit else (lo, mid)
    return text_of(lo)


def timed(text: str, file: str, repeat: int) -> tuple[str, float]:
    best, got = float("inf"), "ok"
    for _ in range(repeat):
        t0 = time.perf_counter()
        try:
            check_source(text, file)
            got = "ok"
        except ShadergenError as e:
            got = next((d.code for d in e.diagnostics if d.severity == "error"), "error")
        best = min(best, time.perf_counter() - t0)
    return got, best


def dsl_cases(tmp: Path):
    scene = "scene s { use m0 targets glsl }\n"
    yield "#15: 2 MB, one list", "material m : skin {\n const c = [" + ",".join(
        ["1"] * 1_000_000) + "]\n}\n", None
    big = materials(1_700_000 // len(MATERIAL))
    yield "#15: 1.7 MB + 30 syntax errors", big + "material bad : skin { s = x(a: ) }\n" * 30, None
    lib = materials(1_900_000 // len(MATERIAL), "l")
    for i in range(9):
        (tmp / f"lib{i}.sg").write_text(lib.replace("material l", f"material l{i}_"))
    yield "#15: nine 1.9 MB imports", "".join(f'import "lib{i}.sg"\n' for i in range(9)) + \
        scene.replace("m0", "l0_0"), tmp / "root.sg"
    yield "limit: materials", up_to(lambda n: materials(n) + scene, MAX_TOKENS), None
    yield "limit: one list", up_to(lambda n: "material m0 : skin {\n const c = [" +
                                   ",".join(["1.5"] * n) + "]\n}\n" + scene, MAX_TOKENS), None
    yield "limit: comments", up_to(lambda n: "//c\n" * n + materials(1) + scene,
                                   MAX_TOKENS), None
    yield "limit: 30 syntax errors", up_to(
        lambda n: materials(n) + scene + "material bad : skin { s = x(a: ) }\n" * 30,
        MAX_TOKENS), None
    half = up_to(lambda n: materials(n, "h"), MAX_TOKENS - 10)
    for i in range(2):
        (tmp / f"half{i}.sg").write_text(half.replace("material h", f"material h{i}_"))
    yield "limit: two imports at the program limit (300k tokens)", \
        'import "half0.sg"\nimport "half1.sg"\n' + scene.replace("m0", "h0_0"), \
        tmp / "root2.sg"


def validate_cases(repeat: int):
    import resource

    from shadergen.dsl import check_file
    from shadergen.pack import build_pack
    from shadergen.plan import make_plan
    from shadergen.validate import validate_pack
    pack = build_pack(make_plan(check_file(ROOT / "examples/showcase.sg").scene(None)))
    for label, isolate in (("showcase, in process", None), ("showcase, isolated", 120.0)):
        best = float("inf")
        for _ in range(repeat):
            r0 = resource.getrusage(resource.RUSAGE_SELF)
            c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
            t0 = time.perf_counter()
            rep = validate_pack(pack, isolate=isolate)
            wall = time.perf_counter() - t0
            r1 = resource.getrusage(resource.RUSAGE_SELF)
            c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
            best = min(best, wall)
        cpu = (r1.ru_utime + r1.ru_stime - r0.ru_utime - r0.ru_stime)
        print(f"{label:55s} {rep.ran:4d} runs  ok={rep.ok}  {best:6.2f} s wall "
              f"(this process {cpu:.2f} s CPU; ended workers "
              f"{c1.ru_utime + c1.ru_stime - c0.ru_utime - c0.ru_stime:.2f} s)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--validate", action="store_true")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        for label, text, file in dsl_cases(tmp):
            got, s = timed(text, str(file or tmp / "x.sg"), args.repeat)
            size = len(text.encode())
            print(f"{label:55s} {size / 1e6:6.2f} MB  {count_tokens(text, 10 ** 7):8d} tokens"
                  f"  {got:12s} {s:6.2f} s")
    if args.validate:
        validate_cases(args.repeat)


if __name__ == "__main__":
    main()
