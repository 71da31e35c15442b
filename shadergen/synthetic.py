"""Synthetic scenes of many materials, for the build benchmark (benchmarks/bench_build.py)
and the incremental-build tests: material i is the skin specular with its own folded
constant (so each material's sources differ) and the uniforms of examples/skin.sg."""
from __future__ import annotations


def many_materials(n: int, bump: int | None = None, targets="glsl, glsl_es, opencl") -> str:
    """A scene `many` of n materials m0..m{n-1}; `bump` changes material bump's constant."""
    lines = []
    for i in range(n):
        lobe = 64 + i % 1000 + (1000 if i == bump else 0)
        lines.append(f"material m{i} : skin {{\n  specular = skin_oily_blinn_phong("
                     f"small_lobe: {1 + i // 1000 % 60}, big_lobe: {lobe}, f0: 0.028, "
                     f"intensity: uniform(0.18), light_pos: uniform)\n}}\n")
    uses = "\n".join("  use " + ", ".join(f"m{j}" for j in range(i, min(i + 20, n)))
                     for i in range(0, n, 20))
    return "".join(lines) + f"\nscene many {{\n{uses}\n  targets {targets}\n" \
                            f"  resolution = (64, 64)\n}}\n"
