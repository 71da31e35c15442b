"""docs/pipeline.md: its ninja and CMake examples, run (when ninja / cmake are installed):
a first build, a no-op second run, and a rebuild exactly when the scene, an import, a
template or a technique.toml changes."""
from __future__ import annotations

import fcntl
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from shadergen.catalog import techniques
from shadergen.testing import EXAMPLES

DOC = Path(__file__).resolve().parent.parent / "docs" / "pipeline.md"
SHADERGEN = str(Path(sys.executable).parent / "shadergen")


def block(lang: str) -> str:
    found = re.findall(rf"```{lang}\n(.*?)```", DOC.read_text(), re.S)
    assert len(found) == 1, f"docs/pipeline.md has {len(found)} {lang} blocks"
    return found[0]


def need(tool: str) -> str:
    path = shutil.which(tool, path=os.pathsep.join([str(Path(sys.executable).parent),
                                                     os.environ.get("PATH", "")]))
    if path is None:
        pytest.skip(f"skipped: {tool} is not installed")
    return path


def scenes(root: Path) -> dict[str, Path]:
    """scenes/skin.sg importing scenes/lib/face.sg (examples/skin.sg split in two)."""
    text = (EXAMPLES / "skin.sg").read_text()
    scene_at = text.index("scene skin")
    (root / "scenes" / "lib").mkdir(parents=True)
    lib = root / "scenes" / "lib" / "face.sg"
    lib.write_text(text[:scene_at])
    main = root / "scenes" / "skin.sg"
    main.write_text('import "lib/face.sg"\n\n' + text[scene_at:])
    return {"scene": main, "import": lib}


def touch(path: Path, restore: list) -> None:
    """A newer mtime; a repository file's original times are put back afterwards (only its
    times are ever changed)."""
    st = path.stat()
    restore.append((path, (st.st_atime_ns, st.st_mtime_ns)))
    # The kernel's clock (as `touch` sets it), not time.time_ns(): files the build writes
    # next get that coarser clock, which may lag time.time_ns() by a tick.
    os.utime(path)
    assert path.stat().st_mtime_ns > st.st_mtime_ns


def touched_files(root: Path) -> list[tuple[str, Path]]:
    t = techniques()["skin_oily_blinn_phong"]
    files = scenes(root)
    return [("scene", files["scene"]), ("import", files["import"]),
            ("template", t.template_path), ("technique.toml", t.folder / "technique.toml")]


def check_rebuilds(root: Path, build, manifest: Path, ran, restat: bool = True
                   ) -> tuple[str, str]:
    """build() runs the build system and returns its output, ran(output) whether shadergen
    ran: touching each input reruns it once (twice where the build system has no restat),
    rewriting nothing as the bytes are the same; a real edit rewrites the manifest."""
    with open(Path(tempfile.gettempdir()) / "shadergen-test-pipeline.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)     # one test at a time touches repository files
        return _check_rebuilds(root, build, manifest, ran, restat)


def _check_rebuilds(root: Path, build, manifest: Path, ran, restat: bool) -> tuple[str, str]:
    files = touched_files(root)
    first = build()
    assert manifest.is_file() and ran(first), first
    stamp = manifest.stat().st_mtime_ns
    again = build()
    assert not ran(again) and manifest.stat().st_mtime_ns == stamp, again
    restore: list = []
    try:
        for what, path in files:
            time.sleep(0.05)          # past the last output's mtime tick
            touch(path, restore)
            out = build()
            assert ran(out), f"touching the {what}: {out}"
            assert manifest.stat().st_mtime_ns == stamp, f"same bytes rewritten: {what}"
            out = build()
            assert not ran(out) or not restat, f"after the {what}: {out}"
    finally:
        for path, times in restore:
            os.utime(path, ns=times)
    lib = files[1][1]
    lib.write_text(lib.read_text().replace("f0: 0.028", "f0: 0.03"))
    out = build()
    assert ran(out) and manifest.stat().st_mtime_ns > stamp, f"an edited import: {out}"
    return first, again


def run(cmd, cwd) -> str:
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout + r.stderr


def test_the_ninja_example(tmp_path):
    ninja = need("ninja")
    text = block("ninja").replace("shadergen = shadergen", f"shadergen = {SHADERGEN}")
    (tmp_path / "build.ninja").write_text(text)
    first, again = check_rebuilds(tmp_path, lambda: run([ninja], tmp_path),
                                  tmp_path / "pack" / "skin" / "manifest.json",
                                  lambda out: "shadergen scenes/skin.sg" in out)
    assert "shadergen scenes/skin.sg" in first
    assert "ninja: no work to do." in again
    deps = run([ninja, "-t", "deps"], tmp_path)
    for name in ("scenes/skin.sg", "scenes/lib/face.sg", "main.j2", "technique.toml",
                 "target.toml"):
        assert name in deps, deps
    assert not (tmp_path / "pack" / "skin" / "manifest.json.d").exists()   # ninja took it
    assert_spirv(tmp_path / "pack" / "skin")


def assert_spirv(pack: Path) -> None:
    """The scene targets vulkan: the same build step put each program's SPIR-V in the pack
    (glslangValidator; without it that build fails with E-binary-tool, exit 3)."""
    manifest = json.loads((pack / "manifest.json").read_text())
    spv = [v["binary"]["file"] for v in manifest["variants"] if v.get("binary")]
    assert spv and all((pack / f).read_bytes()[:4] == b"\x03\x02\x23\x07" for f in spv)


def test_the_cmake_example(tmp_path):
    cmake = need("cmake")
    gen = []
    if shutil.which("ninja") or (Path(sys.executable).parent / "ninja").exists():
        gen = ["-G", "Ninja",
               f"-DCMAKE_MAKE_PROGRAM={need('ninja')}"]
    elif not shutil.which("make"):
        pytest.skip("skipped: neither ninja nor make is installed for cmake")
    (tmp_path / "CMakeLists.txt").write_text(block("cmake"))
    run([cmake, "-S", ".", "-B", "build", *gen, f"-DSHADERGEN={SHADERGEN}"], tmp_path)
    first, again = check_rebuilds(
        tmp_path, lambda: run([cmake, "--build", "build"], tmp_path),
        tmp_path / "build" / "pack" / "skin" / "manifest.json",
        lambda out: "shadergen: pack skin" in out, restat=bool(gen))
    assert "shadergen: pack skin" in first
    assert "shadergen: pack skin" not in again
    assert_spirv(tmp_path / "build" / "pack" / "skin")
