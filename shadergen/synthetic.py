"""Synthetic scenes of many materials, for the build benchmark (benchmarks/bench_build.py)
and the incremental-build tests: material i is the skin specular with its own folded
constant (so each material's sources differ) and the uniforms of examples/skin.sg."""
from __future__ import annotations


from pathlib import Path


def material(i: int, bump: int | None = None) -> str:
    # f0 and intensity's uniform default are left at the declared 0.028 and 0.18: the same
    # programs and manifest as spelling them, in fewer tokens (10,000 materials must fit the
    # checker's token limit, dsl.checker.MAX_TOTAL_TOKENS)
    lobe = 64 + i % 1000 + (1000 if i == bump else 0)
    return (f"material m{i} : skin {{\n  specular = skin_oily_blinn_phong("
            f"small_lobe: {1 + i // 1000 % 60}, big_lobe: {lobe}, "
            f"intensity: uniform, light_pos: uniform)\n}}\n")


def _scene(n: int, targets: str) -> str:
    uses = "\n".join("  use " + ", ".join(f"m{j}" for j in range(i, min(i + 20, n)))
                     for i in range(0, n, 20))
    return f"\nscene many {{\n{uses}\n  targets {targets}\n  resolution = (64, 64)\n}}\n"


def many_materials(n: int, bump: int | None = None, targets="glsl, glsl_es, opencl") -> str:
    """A scene `many` of n materials m0..m{n-1} in one file; `bump` changes material
    bump's constant."""
    return "".join(material(i, bump) for i in range(n)) + _scene(n, targets)


def many_material_files(folder: Path, n: int, bump: int | None = None, per_file: int = 5,
                        targets="glsl, glsl_es, opencl") -> Path:
    """The same scene as a library: lib/f<k>.sg holding `per_file` materials each, many.sg
    importing them (a file is rewritten only when its text changes); returns many.sg."""
    (folder / "lib").mkdir(parents=True, exist_ok=True)
    files = range(0, n, per_file)
    for k in files:
        f = folder / "lib" / f"f{k // per_file}.sg"
        text = "".join(material(i, bump) for i in range(k, min(k + per_file, n)))
        if not f.is_file() or f.read_text() != text:
            f.write_text(text)
    scene = folder / "many.sg"
    text = "".join(f'import "lib/f{k // per_file}.sg"\n' for k in files) + _scene(n, targets)
    if not scene.is_file() or scene.read_text() != text:
        scene.write_text(text)
    return scene
