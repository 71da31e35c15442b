"""techniques/ and targets/ ship inside the wheel and are found from an installed package."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
import venv

import pytest

from shadergen.testing import EXAMPLES, ROOT, require_runner


@pytest.mark.slow
def test_installed_wheel_runs_from_another_directory(tmp_path):
    dist = tmp_path / "dist"
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", dist,
                        str(ROOT)], capture_output=True, text=True, timeout=600)
    if r.returncode != 0:
        pytest.skip(f"cannot build a wheel here (no build backend reachable?): {r.stderr[-400:]}")
    wheel = next(dist.glob("shadergen-*.whl"))
    env_dir = tmp_path / "venv"
    venv.create(env_dir, with_pip=True)
    py = env_dir / "bin" / "python"
    clean = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    r = subprocess.run([py, "-m", "pip", "install", "-q", "--no-deps", wheel], env=clean,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    # Dependencies come from the test interpreter's site-packages (PYTHONPATH processes no
    # .pth files, so the editable checkout itself stays invisible).
    env = {**os.environ, "PYTHONPATH": sysconfig.get_paths()["purelib"] + os.pathsep +
           sysconfig.get_paths()["platlib"]}
    work = tmp_path / "elsewhere"
    work.mkdir()
    shutil.copytree(EXAMPLES, work, dirs_exist_ok=True)   # the showcase imports its siblings
    where = subprocess.run([py, "-c", "import shadergen.resources as r, shadergen; "
                            "print(shadergen.__file__); print(r.techniques_root()); "
                            "print(r.targets_root())"],
                           cwd=work, env=env, capture_output=True, text=True, check=True)
    for line in where.stdout.split():
        assert str(env_dir) in line, where.stdout       # the wheel's copy, not the checkout
    exe = env_dir / "bin" / "shadergen"
    r = subprocess.run([exe, "list", "--json"], cwd=work, env=env, capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "skin_oily_blinn_phong" in r.stdout
    r = subprocess.run([exe, "build", "showcase.sg"], cwd=work, env=env, capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert (work / "out/showcase/manifest.json").is_file()
    require_runner("glsl"), require_runner("opencl")
    r = subprocess.run([exe, "validate", "showcase.sg"], cwd=work, env=env,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
