"""The vulkan target: glsl's declaration and prelude with entry points of its own, its SPIR-V
shipped beside every source (valid for Vulkan 1.1, cached by source hash), listed in the
manifest, and what happens where a tool or the driver is missing or the prelude is broken."""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys

import jinja2
import pytest
from click.testing import CliRunner

from shadergen import binaries, render
from shadergen.cli import main
from shadergen.render import render_source
from shadergen.target import targets
from shadergen.testing import EXAMPLES, require_runner, runner_for

SHOWCASE = str(EXAMPLES / "showcase.sg")
SKIN = str(EXAMPLES / "skin.sg")            # one vulkan program: the subprocess tests
SKIN_EXTRA = str(EXAMPLES / "skin_extra.sg")  # nine


def cli(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def need(tool: str) -> str:
    path = shutil.which(tool)
    if not path:
        pytest.skip(f"skipped: {tool} is not installed")
    return path


def test_vulkan_derives_from_glsl_and_holds_only_its_differences():
    vk, gl = targets()["vulkan"], targets()["glsl"]
    assert vk.inherit == "glsl" and vk.lineage == (vk.folder, gl.folder)
    assert vk.types == gl.types and vk.options["precision_spec"] == "glsl"
    # glsl's words, then GL_KHR_vulkan_glsl's own (glsl/test_target.py has glslang reject each)
    assert vk.options["reserved"][:len(gl.options["reserved"])] == gl.options["reserved"]
    assert {"sampler", "texture2D", "subpassInput"} <= set(vk.options["reserved"]) - \
        set(gl.options["reserved"])
    assert vk.prelude_path == gl.prelude_path
    assert vk.stages == ["frag", "comp"]
    for stage in vk.stages:
        assert vk.entry_path_for(stage).parent == vk.folder
        src = render_source(vk, "", "e", textures=["t"], outputs=["o"], stage=stage)
        assert "layout(set = 0, binding = 0) uniform sampler2D t;" in src
        assert "layout(push_constant, std140) uniform SG_Params" in src
        assert "uniform ivec2 sg_size;" not in src      # inside the block, not loose
    assert binaries.declared(vk)["ext"] == "spv" and binaries.declared(gl) is None


@pytest.fixture(scope="module")
def showcase_pack(tmp_path_factory):
    need("glslangValidator")
    out = tmp_path_factory.mktemp("vk")
    r = cli("build", SHOWCASE, "--target", "vulkan", "--out", out)
    assert r.exit_code == 0, r.output
    return out / "showcase"


def test_every_spv_of_the_showcase_pack_passes_spirv_val(showcase_pack):
    """Must show: each source has its module beside it, listed with its hash in the
    manifest, and spirv-val (run here, not trusting the build's own check) accepts it."""
    val = need("spirv-val")
    m = json.loads((showcase_pack / "manifest.json").read_text())
    variants = [v for v in m["variants"] if v["target"] == "vulkan"]
    assert variants and {v["technique"] for v in variants} >= {"skin_oily_blinn_phong"}
    spv = sorted(showcase_pack.rglob("*.spv"))     # one a program, and the vertex program's
    programs = {v["binary"]["file"] for v in variants}     # uses may share a program
    assert len(spv) == len(programs) + 1 and (showcase_pack / "sg_fullscreen.spv") in spv
    assert "sg_fullscreen.spv" in m["support"] and "sg_fullscreen.vk.vert" in m["support"]
    for v in variants:
        b = v["binary"]
        assert v["file"].endswith(".vk.frag") and b["file"] == v["file"][:-len("vk.frag")] + "spv"
        data = (showcase_pack / b["file"]).read_bytes()
        assert hashlib.sha256(data).hexdigest() == b["sha256"]
        r = subprocess.run([val, "--target-env", "vulkan1.1", str(showcase_pack / b["file"])],
                           capture_output=True, text=True)
        assert r.returncode == 0, (b["file"], r.stdout + r.stderr)
    r = subprocess.run([val, "--target-env", "vulkan1.1", str(showcase_pack / "sg_fullscreen.spv")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def test_a_pack_on_disk_runs_its_own_spv(showcase_pack, tmp_path):
    """Validating a pack folder runs the .spv files as they are; one that is not its
    source's compile (swapped for another program's, or the source edited after the build)
    is that backend's error, a missing one a pack error (exit 2)."""
    require_runner("vulkan")
    pack = tmp_path / "p"
    shutil.copytree(showcase_pack, pack)
    r = cli("validate", pack, "--technique", "skin_oily_blinn_phong", "--require-backends")
    assert r.exit_code == 0, r.output
    m = json.loads((pack / "manifest.json").read_text())
    spec = next(v for v in m["variants"] if v["technique"] == "skin_oily_blinn_phong")
    other = next(v for v in m["variants"] if v["technique"] == "skin_cook_torrance")
    shutil.copy(pack / other["binary"]["file"], pack / spec["binary"]["file"])
    r = cli("validate", pack, "--technique", "skin_oily_blinn_phong")
    assert r.exit_code == 1, r.output
    assert f"{spec['binary']['file']} is not the compile of {spec['file']}" in r.output
    (pack / spec["binary"]["file"]).unlink()
    r = cli("validate", pack)
    assert r.exit_code == 2 and "missing compiled" in r.output


def test_a_rebuild_runs_no_compiler(tmp_path, monkeypatch):
    """glslangValidator's output is cached by the hash of what it is made from: a second
    build of the same scene compiles nothing, and gives the same bytes."""
    need("glslangValidator")
    monkeypatch.setenv("SHADERGEN_BINARY_CACHE", str(tmp_path / "cache"))
    calls = []
    real = subprocess.run

    def counting(cmd, *a, **kw):
        calls.append(os.path.basename(cmd[0]))
        return real(cmd, *a, **kw)
    monkeypatch.setattr(binaries.subprocess, "run", counting)
    builds = []
    for out in ("a", "b"):
        calls.clear()
        r = cli("build", SKIN_EXTRA, "--target", "vulkan", "--out", tmp_path / out, "-q")
        assert r.exit_code == 0, r.output
        builds.append(list(calls))
    first = builds[0].count("glslangValidator")
    programs = len(list((tmp_path / "a").rglob("*.spv")))
    assert programs and first >= programs      # each program (the version probe may add 1)
    assert "glslangValidator" not in builds[1] and "spirv-val" not in builds[1]
    for f in (tmp_path / "a").rglob("*.spv"):
        assert f.read_bytes() == (tmp_path / "b" / f.relative_to(tmp_path / "a")).read_bytes()


def _planted_env(monkeypatch):
    """The template environment with an error planted at the end of the prelude the vulkan
    target renders with (its own or inherited)."""
    env = render._env()
    name = render._rel(targets()["vulkan"].prelude_path)
    source, _, _ = env.loader.get_source(env, name)
    planted = jinja2.Environment(
        loader=jinja2.ChoiceLoader([jinja2.DictLoader(
            {name: source + "float sg_planted = vec2(1.0);   // planted: no such conversion\n"}),
            env.loader]),
        undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True,
        keep_trailing_newline=True, autoescape=False)
    monkeypatch.setattr(render, "_env", lambda: planted)


def test_a_planted_error_in_the_vulkan_prelude_fails_validation(monkeypatch, tmp_path):
    """Must show: the compile error of the shipped form is the vulkan backend's error
    (validation exits 1 with glslang's words), and a build refuses to write the pack."""
    need("glslangValidator")
    require_runner("vulkan")
    _planted_env(monkeypatch)
    monkeypatch.setenv("SHADERGEN_BINARY_CACHE", str(tmp_path / "cache"))
    r = cli("validate", SHOWCASE, "--target", "vulkan", "--technique", "skin_oily_blinn_phong")
    assert r.exit_code == 1, r.output
    assert "vulkan: compile failed" in r.output and "cannot convert" in r.output
    r = CliRunner().invoke(main, ["build", SHOWCASE, "--target", "vulkan", "--out",
                                  str(tmp_path / "out")])
    assert r.exit_code == 70 and "glslangValidator rejected" in r.output
    assert not (tmp_path / "out" / "showcase").exists()


def _cli_in_subprocess(args, env):
    return subprocess.run([sys.executable, "-m", "shadergen", *args], capture_output=True,
                          text=True, env={**os.environ, **env}, timeout=600)


def test_no_vulkan_driver_is_skipped_with_the_reason_and_exit_3_when_required(tmp_path):
    """Where the loader finds no driver (VK_ICD_FILENAMES naming none), validation says
    `skipped: vulkan: <why>`; with --require-backends it exits 3."""
    need("glslangValidator")
    env = {"VK_ICD_FILENAMES": str(tmp_path / "none.json"),
           "VK_DRIVER_FILES": str(tmp_path / "none.json")}
    args = ["validate", SKIN, "--target", "vulkan"]
    r = _cli_in_subprocess(args, env)
    assert "skipped: vulkan: no Vulkan driver" in r.stderr, r.stderr
    assert r.returncode == 3            # nothing else ran
    r = _cli_in_subprocess(args + ["--target", "glsl", "--require-backends"], env)
    assert "skipped: vulkan:" in r.stderr and r.returncode == 3, r.stderr


def test_no_glslang_skips_vulkan_validation_and_fails_its_build(tmp_path):
    """Without the compiler no module can be made: validation skips the backend with the
    reason, a build exits 3 (a missing tool), naming the package to install."""
    runner_for("vulkan")
    bare = tmp_path / "bin"
    bare.mkdir()
    os.symlink(sys.executable, bare / "python")
    env = {"PATH": str(bare)}
    r = _cli_in_subprocess(["validate", SKIN, "--target", "vulkan", "--require-backends"], env)
    assert "skipped: vulkan: glslangValidator is not installed (apt install glslang-tools)" \
        in r.stderr and r.returncode == 3, r.stderr
    r = _cli_in_subprocess(["build", SKIN, "--target", "vulkan", "--out", str(tmp_path / "o")],
                           env)
    assert r.returncode == 3 and "glslangValidator is not installed" in r.stderr, r.stderr
