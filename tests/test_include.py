"""`-I DIR`: folders of a studio's own techniques, found and checked like the built-in ones.

The technique roots and the caches depending on them are process-wide, so every test here runs
the CLI (or the API) in a subprocess: the added roots never leak into other tests.
"""
from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from shadergen.resources import techniques_root

SCENE = """\
material face : skin {
  specular = studio_blinn(small_lobe: 12, big_lobe: 96, f0: 0.028,
                          intensity: uniform(0.18), light_pos: uniform)
}

scene studio {
  use face
  targets glsl, opencl
  resolution = (32, 32)
}
"""


def _studio_technique(techs: Path, name: str = "studio_blinn") -> Path:
    """A copy of skin_oily_blinn_phong named `name`: its reference renamed, its inputs.py left
    out (it reuses the built-in input kinds, which may be registered only once), and its
    functions.j2 including a built-in _lib template."""
    src = techniques_root() / "skin_oily_blinn_phong"
    dst = techs / name
    shutil.copytree(src, dst, ignore=shutil.ignore_patterns("__pycache__", "inputs.py"))
    toml = dst / "technique.toml"
    toml.write_text(toml.read_text().replace('name = "skin_oily_blinn_phong"',
                                             f'name = "{name}"', 1))
    ref = dst / "reference.py"
    ref.write_text(ref.read_text().replace('@reference("skin_oily_blinn_phong")',
                                           f'@reference("{name}")'))
    (dst / "functions.j2").write_text('{% include "_lib/skin_specular.j2" %}\n')
    return dst


def sg(*args, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "shadergen", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=300)


@pytest.fixture
def studio(tmp_path: Path) -> Path:
    techs = tmp_path / "techs"
    techs.mkdir()
    _studio_technique(techs)
    (tmp_path / "scene.sg").write_text(SCENE)
    return tmp_path


def test_build_with_include_and_depfile(studio: Path):
    r = sg("build", "-I", "techs", "scene.sg", "-o", "pack", "--depfile", "pack.d", cwd=studio)
    assert r.returncode == 0, r.stderr
    manifest = json.loads((studio / "pack" / "manifest.json").read_text())
    assert "studio_blinn" in json.dumps(manifest)
    deps = (studio / "pack.d").read_text()
    folder = (studio / "techs" / "studio_blinn").resolve()
    for f in ("technique.toml", "main.j2"):
        assert str(folder / f) in deps, deps
    assert "_lib/skin_specular.j2" in deps         # a built-in include of the user template
    # without -I the technique is unknown: a located DSL error
    r = sg("build", "scene.sg", "-o", "pack2", cwd=studio)
    assert r.returncode == 2 and "studio_blinn" in r.stderr


def test_check_and_list(studio: Path):
    r = sg("check", "-I", "techs", "scene.sg", cwd=studio)
    assert r.returncode == 0, r.stderr
    r = sg("list", "-I", "techs", "--json", cwd=studio)
    assert r.returncode == 0, r.stderr
    names = [t["name"] for t in json.loads(r.stdout)]
    assert "studio_blinn" in names and "skin_oily_blinn_phong" in names
    assert names.index("studio_blinn") > names.index("skin_oily_blinn_phong")   # after built-ins


def test_api_include(studio: Path):
    code = ("from shadergen import api; "
            "print(api.build('scene.sg', output='apipack', include=['techs']))")
    r = subprocess.run([sys.executable, "-c", code], cwd=studio, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert (studio / "apipack" / "manifest.json").is_file()


@pytest.mark.parametrize("target", ["glsl", "opencl"])
def test_validate_with_include(studio: Path, target: str):
    from shadergen.runners import can_start
    if not can_start(target):
        pytest.skip(f"the {target} runner cannot start here (no driver/device)")
    r = sg("validate", "-I", "techs", "scene.sg", "--target", target, "--size", "32x32",
           "--no-progress", "--require-backends", cwd=studio)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "validation passed" in r.stdout


def test_name_clash_with_builtin_names_both_folders(tmp_path: Path):
    techs = tmp_path / "techs"
    techs.mkdir()
    _studio_technique(techs, "skin_oily_blinn_phong")
    (tmp_path / "scene.sg").write_text(SCENE)
    r = sg("build", "-I", "techs", "scene.sg", cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert str(techniques_root() / "skin_oily_blinn_phong") in r.stderr
    assert str((techs / "skin_oily_blinn_phong").resolve()) in r.stderr
    assert "Traceback" not in r.stderr


def test_name_clash_between_user_folders(studio: Path):
    other = studio / "more"
    other.mkdir()
    _studio_technique(other)
    r = sg("list", "-I", "techs", "-I", "more", cwd=studio)
    assert r.returncode == 2 and "declared twice" in r.stderr
    assert "techs" in r.stderr and "more" in r.stderr


def test_missing_or_empty_include_dir(studio: Path):
    r = sg("build", "-I", "nowhere", "scene.sg", cwd=studio)
    assert r.returncode == 2 and "-I nowhere" in r.stderr and "no such folder" in r.stderr
    (studio / "empty").mkdir()
    r = sg("validate", "-I", "empty", "scene.sg", cwd=studio)
    assert r.returncode == 2 and "no technique folder" in r.stderr
