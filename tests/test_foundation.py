"""The thin end-to-end slice: CLI commands, packs, validation that can fail, skips."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from shadergen.testing import EXAMPLES, ROOT, require_runner, use_file
from shadergen.catalog import techniques
from shadergen.cli import main

SHOWCASE = str(EXAMPLES / "showcase.sg")   # every technique: the main job
SKIN = str(EXAMPLES / "skin.sg")           # one material: the small, fast cases


def cli(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def shadergen_proc(*args, env=None, cwd=None):
    """Run the real CLI in a subprocess (fresh backends, e.g. under other env variables)."""
    return subprocess.run([sys.executable, "-m", "shadergen", *map(str, args)],
                          capture_output=True, text=True, env={**os.environ, **(env or {})},
                          cwd=cwd or ROOT, timeout=300)


@pytest.mark.parametrize("command", ["build", "check", "validate", "list"])
def test_every_command_has_help_with_an_example(command):
    r = cli(command, "--help")
    assert r.exit_code == 0
    assert "Example" in r.output and "shadergen " + command in r.output


def test_list_json_describes_every_technique():
    r = cli("list", "--json")
    assert r.exit_code == 0
    data = json.loads(r.output)
    assert [t["name"] for t in data] == sorted(techniques())
    skin = next(t for t in data if t["name"] == "skin_oily_blinn_phong")
    assert skin["category"] == "skin" and skin["seed_slides"] == [51, 52, 53]
    assert set(skin["targets"]) >= {"glsl", "opencl"}
    f0 = next(p for p in skin["parameters"] if p["name"] == "f0")
    assert f0["type"] == "float" and f0["default"] == 0.028 and f0["range"] == [0.0, 1.0]
    for t in data:
        assert t["seed_slides"] and t["parameters"] is not None and t["category"]


def test_build_writes_a_deterministic_pack_with_manifest(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    for out in (a, b):
        assert cli("build", SHOWCASE, "--out", out).exit_code == 0
    files = sorted(p.relative_to(a).as_posix() for p in a.rglob("*") if p.is_file())
    assert "showcase/manifest.json" in files
    assert use_file(a / "showcase", "face/specular.frag").is_file()
    assert use_file(a / "showcase", "face/specular.cl").is_file()
    for f in files:                     # byte-identical, and no absolute paths leak in
        data = (a / f).read_bytes()     # (compiled modules too: the .spv files are binary)
        assert data == (b / f).read_bytes()
        assert str(tmp_path).encode() not in data and str(ROOT).encode() not in data
    m = json.loads((a / "showcase/manifest.json").read_text())
    assert m["scene"] == "showcase" and {"glsl", "opencl"} <= set(m["targets"])
    assert m["targets"] == sorted(m["targets"])
    v = next(x for x in m["variants"] if x["target"] == "opencl")
    assert v["technique"] == "skin_oily_blinn_phong" and v["entry"].startswith("sg_skin_oily_blinn_phong_")
    assert [u["name"] for u in v["uniforms"]] == ["u_intensity", "u_light_pos"]


def test_constants_are_folded_and_uniforms_declared(tmp_path):
    cli("build", SHOWCASE, "--out", tmp_path)
    cl_src = use_file(tmp_path / "showcase", "face/specular.cl").read_text()
    glsl = use_file(tmp_path / "showcase", "face/specular.frag").read_text()
    assert "0.028f" in cl_src and "u_f0" not in cl_src           # constant folded
    assert "const float u_intensity" in cl_src                   # uniform as kernel argument
    assert "uniform float u_intensity;" in glsl and "0.028" in glsl
    assert "double" not in cl_src


@pytest.mark.slow          # the whole showcase, every backend: ~50 s of a 2-core run
def test_validate_showcase_passes_on_both_backends():
    require_runner("glsl"), require_runner("opencl")
    r = cli("validate", SHOWCASE)
    assert r.exit_code == 0, r.output
    assert "glsl~opencl" in r.output and "validation passed" in r.output


@pytest.mark.parametrize("target,ext,old,new", [
    ("opencl", "cl", "0.028f", "0.03f"),          # a wrong Fresnel F0 in one backend
    ("glsl", "frag", "0.25 + 0.75", "0.25 + 0.7"),  # a wrong gloss remap in the other
])
def test_a_planted_error_in_one_backend_fails_validation(tmp_path, target, ext, old, new):
    require_runner("glsl"), require_runner("opencl")
    assert cli("build", SKIN, "--out", tmp_path).exit_code == 0
    src = use_file(tmp_path / "skin", f"face/specular.{ext}")
    text = src.read_text()
    assert old in text
    src.write_text(text.replace(old, new))
    r = cli("validate", tmp_path / "skin")
    assert r.exit_code == 1, r.output
    bad = [line for line in r.output.splitlines() if "FAIL" in line]
    assert any(f" {target} " in line for line in bad)       # the planted backend vs reference
    assert any("glsl~opencl" in line for line in bad)       # and the backends disagree
    other = "glsl" if target == "opencl" else "opencl"
    assert not any(f" {other} " in line for line in bad)    # the untouched one still passes


def test_an_unavailable_backend_is_reported_skipped_never_passed():
    require_runner("glsl")
    env = {"SHADERGEN_CL_PLATFORM": "no-such-platform"}
    r = shadergen_proc("validate", SKIN, env=env)
    assert r.returncode == 0, r.stderr
    assert "skipped: opencl: no OpenCL platform matches" in r.stderr
    assert "SKIPPED" in r.stdout
    r = shadergen_proc("validate", SKIN, "--require-backends", env=env)
    assert r.returncode == 3


def test_nothing_runnable_is_exit_3_not_a_pass():
    env = {"SHADERGEN_CL_PLATFORM": "no-such-platform", "SHADERGEN_GL_BACKEND": "no-such-gl",
           "SHADERGEN_VK_DEVICE": "99"}
    r = shadergen_proc("validate", SKIN, env=env)
    assert r.returncode == 3
    assert "nothing was validated" in r.stderr


def test_dsl_error_is_file_line_col_with_exit_2(tmp_path):
    bad = tmp_path / "bad.sg"
    bad.write_text("material m : skin {\n  specular = skin_oily_blin_phong(f0: 0.02)\n}\n"
                   "scene s { use m }\n")
    r = shadergen_proc("check", bad)
    assert r.returncode == 2
    assert f"{bad}:2:14: error: unknown technique 'skin_oily_blin_phong'" in r.stderr
    assert "did you mean 'skin_oily_blinn_phong'?" in r.stderr
    assert "Traceback" not in r.stderr


def test_failed_build_leaves_the_previous_pack_untouched(tmp_path):
    assert cli("build", SKIN, "--out", tmp_path).exit_code == 0
    manifest = tmp_path / "skin/manifest.json"
    before = manifest.read_bytes()
    bad = tmp_path / "skin.sg"
    bad.write_text(Path(SKIN).read_text().replace("f0: 0.028", "f0: 7"))
    r = CliRunner().invoke(main, ["build", str(bad), "--out", str(tmp_path),
                                  "--depfile", str(tmp_path / "dep.d")])
    assert r.exit_code == 2 and "out of range" in r.output
    assert manifest.read_bytes() == before and not (tmp_path / "dep.d").exists()


def test_depfile_is_sorted_and_escaped(tmp_path):
    spaced = tmp_path / "my scenes"
    spaced.mkdir()
    scene = spaced / "show#case.sg"
    scene.write_text(Path(SKIN).read_text())
    dep = tmp_path / "out.d"
    assert cli("build", scene, "--out", tmp_path / "out", "--depfile", dep).exit_code == 0
    text = dep.read_text()
    assert "my\\ scenes/show\\#case.sg" in text
    deps = [d.strip(" \\") for d in text.splitlines()[1:]]
    assert deps == sorted(deps) and any(d.endswith("main.j2") for d in deps)


def test_python_dash_m_runs_the_cli():
    r = shadergen_proc("--version")
    assert r.returncode == 0 and "shadergen" in r.stdout


def test_depfile_names_every_template_the_output_was_rendered_from(tmp_path):
    dep = tmp_path / "glass.d"
    r = cli("build", EXAMPLES / "glass.sg", "--out", tmp_path / "out", "--depfile", dep)
    assert r.exit_code == 0, r.output
    deps = {Path(d.strip(" \\")).as_posix() for d in dep.read_text().splitlines()[1:]}
    for suffix in ("examples/glass.sg", "glass_fresnel/main.j2", "glass_fresnel/functions.j2",
                   "_lib/glass_fresnel.j2", "_lib/pyramid_sample.j2", "opencl/prelude.j2",
                   "glsl/entry.j2"):
        assert any(d.endswith(suffix) for d in deps), suffix


def test_the_readme_python_api_example_runs(monkeypatch):
    require_runner("glsl"), require_runner("opencl")
    text = (ROOT / "README.md").read_text()
    code = text.split("```python\n", 1)[1].split("```", 1)[0]
    monkeypatch.chdir(ROOT)
    scope: dict = {}
    exec(compile(code, "README.md", "exec"), scope)
    import numpy as np
    assert scope["report"].ok
    assert np.abs(scope["out"]["specular"] - scope["ref"]["specular"]).max() < 1e-5


@pytest.mark.parametrize("command", ["build", "validate"])
def test_outside_imports_are_refused_unless_allowed(tmp_path, command):
    (tmp_path / "lib.sg").write_text(Path(SKIN).read_text().split("scene skin")[0])
    scenes = tmp_path / "scenes"
    scenes.mkdir()
    (scenes / "s.sg").write_text('import "../lib.sg"\nscene s { use face  targets opencl }\n')
    args = [command, scenes / "s.sg"] + (["--out", tmp_path / "out"] if command == "build" else [])
    r = cli(*args)
    assert r.exit_code == 2 and "outside" in r.output, r.output
    if command == "validate":
        require_runner("opencl")
    assert cli(*args, "--allow-outside-imports").exit_code == 0


def test_long_source_lines_are_shown_as_a_window_around_the_caret():
    from shadergen.errors import Diagnostic, Span
    line = "x" * 500 + "BAD" + "y" * 500
    d = Diagnostic("bad thing", Span("f.sg", 1, 501, 1, 504))
    src, caret = d.render({"f.sg": line}).splitlines()[1:3]
    assert len(src) < 120 and src.startswith("  ...") and src.endswith("...")
    assert src[caret.index("^"):caret.index("^") + 3] == "BAD" and caret.endswith("^~~")


@pytest.mark.parametrize("budget,code", [("1e-4", 0), ("1e-9", 1)])
def test_the_scenes_error_budget_tightens_every_tolerance(tmp_path, budget, code):
    require_runner("glsl"), require_runner("opencl")
    scene = tmp_path / "skin.sg"       # measured ~4e-8: inside 1e-4, over 1e-9
    scene.write_text(Path(SKIN).read_text().replace(
        "resolution = (128, 128)", f"resolution = (32, 32)\n  error_budget = {budget}"))
    r = cli("validate", scene)
    assert r.exit_code == code, r.output
    assert cli("build", scene, "--out", tmp_path / "out").exit_code == 0
    assert json.loads((tmp_path / "out/skin/manifest.json").read_text())["error_budget"] == \
        float(budget)
    assert cli("validate", tmp_path / "out/skin").exit_code == code


def test_a_size_below_a_techniques_minimum_is_bad_input():
    r = cli("validate", EXAMPLES / "semi_transparent.sg", "--size", "1x64")
    assert r.exit_code == 2 and "needs images of at least 2x2" in r.output


def test_a_reference_without_a_number_fails_the_case_instead_of_passing_it(monkeypatch):
    require_runner("opencl")
    import numpy as np

    from shadergen.reference import REFERENCES
    real = REFERENCES["skin_oily_blinn_phong"]

    def nan_somewhere(inputs, params):
        out = real(inputs, params)
        out["specular"][0, 0, 0] = np.nan
        return out
    monkeypatch.setitem(REFERENCES, "skin_oily_blinn_phong", nan_somewhere)
    r = cli("validate", SKIN, "--backend", "opencl", "--size", "16x16")
    assert r.exit_code == 1 and "is NaN/Inf in 1 value(s)" in r.output


def test_an_unwritable_output_is_bad_input_not_a_traceback(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    r = shadergen_proc("build", SKIN, "--out", blocker / "out")
    assert r.returncode == 2 and "cannot access" in r.stderr and "Traceback" not in r.stderr
    r = shadergen_proc("validate", SKIN, "--seed", "-1")
    assert r.returncode == 2 and "Traceback" not in r.stderr


@pytest.mark.parametrize("edit,words", [
    (lambda m: m.update(generator="shadergen 0.0.1"), "rebuild the pack with this shadergen"),
    (lambda m: m["variants"][0]["params"]["f0"].update(value="abc"), "parameter f0 = 'abc'"),
    (lambda m: m["variants"][0]["params"]["f0"].update(value=7.0), "outside its range [0, 1]"),
    (lambda m: m["variants"][0]["params"].pop("f0"), "parameters do not match"),
    (lambda m: m["variants"][0].update(file="../../../etc/passwd"), "lies outside the pack"),
    (lambda m: m.pop("variants"), "manifest is malformed"),
    (lambda m: m.update(resolution=[0, -3]), "manifest is malformed"),
    (lambda m: m.update(error_budget="big"), "error_budget"),
    (lambda m: m["variants"][0].update(outputs=[]), "outputs differ"),
    (lambda m: m["variants"][0].update(entry="main2"), "entry differ"),
    (lambda m: m["variants"][0]["inputs"][0].update(format="unorm8"), "inputs differ"),
    (lambda m: m["variants"][0]["params"]["intensity"].update(uniform="false"), "uniform = 'false'"),
    (lambda m: m["variants"][0]["params"]["small_lobe"].update(value=float("inf")), "is not a float"),
    (lambda m: m["variants"].append(dict(m["variants"][0])), "listed twice"),
])
def test_an_edited_or_foreign_manifest_is_refused_clearly(tmp_path, edit, words):
    assert cli("build", SKIN, "--out", tmp_path).exit_code == 0
    mpath = tmp_path / "skin/manifest.json"
    m = json.loads(mpath.read_text())
    edit(m)
    mpath.write_text(json.dumps(m))
    r = cli("validate", tmp_path / "skin")
    assert r.exit_code == 2 and words in r.output, r.output


def test_outputs_get_the_umasks_permissions_and_fmt_keeps_mode_and_links(tmp_path):
    import os
    import stat
    old = os.umask(0o022)
    try:
        assert cli("build", SKIN, "--out", tmp_path / "out", "--depfile",
                   tmp_path / "d.d").exit_code == 0
        mode = lambda p: stat.S_IMODE(os.stat(p).st_mode)   # noqa: E731
        assert mode(tmp_path / "out/skin") == 0o755
        assert mode(tmp_path / "out/skin/manifest.json") == 0o644
        assert mode(tmp_path / "d.d") == 0o644
        real = tmp_path / "real.sg"
        real.write_text(Path(SKIN).read_text().replace("scene skin {", "scene skin {   "))
        os.chmod(real, 0o664)
        link = tmp_path / "link.sg"
        link.symlink_to(real)
        assert cli("fmt", link).exit_code == 0
        assert link.is_symlink() and mode(real) == 0o664
        assert "scene skin {\n" in real.read_text()
    finally:
        os.umask(old)


def test_a_failed_pack_swap_leaves_the_old_pack(tmp_path, monkeypatch):
    import errno

    import shadergen.atomic as atomic
    assert cli("build", SKIN, "--out", tmp_path).exit_code == 0
    before = (tmp_path / "skin/manifest.json").read_bytes()
    scene = tmp_path / "skin.sg"
    scene.write_text(Path(SKIN).read_text().replace("f0: 0.028", "f0: 0.03"))

    def no_space(tmp, dest):
        raise OSError(errno.ENOSPC, "No space left on device", str(dest))
    monkeypatch.setattr(atomic, "swap_in", no_space)
    r = cli("build", scene, "--out", tmp_path)
    assert r.exit_code == 2 and "No space left" in r.output
    assert (tmp_path / "skin/manifest.json").read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["skin", "skin.sg"]


def test_device_mistakes_are_said_not_silently_skipped():
    r = cli("validate", SKIN, "--device", "opencl=pocl:abc")
    assert r.exit_code == 2 and "expected NAME[:INDEX]" in r.output
    # a malformed index in the environment is bad input (#15: exit 2, not a skip)
    r = shadergen_proc("validate", SKIN, "--backend", "opencl", "--require-backends",
                       env={"SHADERGEN_CL_DEVICE": "-1"})
    assert r.returncode == 2 and "SHADERGEN_CL_DEVICE='-1' is not a device index" in r.stderr


def test_validate_markdown_gives_one_row_per_technique():
    require_runner("glsl"), require_runner("opencl")
    r = cli("validate", SKIN, "--markdown", "--size", "16x16")
    assert r.exit_code == 0
    rows = [ln for ln in r.output.splitlines() if ln.startswith("| `")]
    assert len(rows) == 1 and rows[0].startswith("| `skin_oily_blinn_phong` |")
    assert rows[0].rstrip().endswith("| 1e-05 |")


def test_a_pack_folder_that_is_a_link_is_rebuilt_where_it_points(tmp_path):
    real = tmp_path / "real"
    assert cli("build", SKIN, "--out", real).exit_code == 0
    (tmp_path / "out").mkdir()
    (tmp_path / "out/skin").symlink_to(real / "skin")
    # a file of the older build that this one does not make goes (a file the older build's
    # manifest does not name would be a user's, and is refused: tests/test_hardening_inputs)
    cl = use_file(real / "skin", "face/specular.cl")
    assert cl.is_file()
    assert cli("build", SKIN, "--out", tmp_path / "out", "--target", "glsl").exit_code == 0
    assert (tmp_path / "out/skin").is_symlink()
    assert not cl.exists()
    assert (real / "skin/manifest.json").is_file()
    assert sorted(p.name for p in real.iterdir()) == ["skin"]


def test_fmt_refuses_a_read_only_file(tmp_path):
    import os
    f = tmp_path / "ro.sg"
    f.write_text(Path(SKIN).read_text().replace("scene skin {", "scene skin {  "))
    os.chmod(f, 0o444)
    before = f.read_text()
    r = cli("fmt", f)
    assert r.exit_code == 2 and "read-only" in r.output and f.read_text() == before


def test_markdown_marks_a_failing_backend_and_prints_only_the_table(tmp_path):
    require_runner("glsl"), require_runner("opencl")
    assert cli("build", SKIN, "--out", tmp_path).exit_code == 0
    cl_src = use_file(tmp_path / "skin", "face/specular.cl")
    cl_src.write_text(cl_src.read_text().replace("0.028f", "0.03f"))
    r = CliRunner().invoke(main, ["validate", str(tmp_path / "skin"), "--markdown"])
    assert r.exit_code == 1
    assert all(ln.startswith("|") for ln in r.stdout.splitlines())
    row = next(ln for ln in r.stdout.splitlines() if "skin_oily" in ln).split("|")
    assert row[4].strip() == "FAIL" and row[2].strip() != "FAIL"   # opencl column, glsl column


@pytest.mark.parametrize("bug", [ZeroDivisionError("planted bug"),
                                 OSError("libEGL.so: cannot open shared object")])
def test_a_bug_is_exit_70_with_a_traceback(monkeypatch, bug):
    """Anything but a user's mistake, an OSError naming no file (a library) included."""
    import shadergen.api as api_mod      # `build` plans through the API (api.build_scene)

    def broken(*a, **k):
        raise bug
    monkeypatch.setattr(api_mod, "make_plan", broken)
    r = CliRunner().invoke(main, ["build", SKIN, "--out", "/tmp/unused-sg"])
    assert r.exit_code == 70 and "internal error" in r.output


def test_depfile_lists_the_declarations_folded_into_the_sources(tmp_path):
    # technique.toml defaults and target.toml spellings are folded in: edit one, rebuild
    dep = tmp_path / "skin.d"
    assert cli("build", SKIN, "--out", tmp_path / "out", "--depfile", dep).exit_code == 0
    deps = {Path(d.strip(" \\")).as_posix() for d in dep.read_text().splitlines()[1:]}
    for suffix in ("skin_oily_blinn_phong/technique.toml", "glsl/target.toml",
                   "glsl_es/target.toml", "opencl/target.toml"):
        assert any(d.endswith(suffix) for d in deps), suffix


def test_depfile_refuses_what_it_cannot_spell_or_would_overwrite(tmp_path):
    colon = tmp_path / "a:b"
    colon.mkdir()
    scene = colon / "skin.sg"
    scene.write_text(Path(SKIN).read_text())
    dep = tmp_path / "ok.d"
    assert cli("build", scene, "--out", tmp_path / "out", "--depfile", dep).exit_code == 0
    assert "a\\:b/skin.sg" in dep.read_text()
    # a newline would start a make rule of its own: refused, nothing written
    nl = tmp_path / "x\ny"
    nl.mkdir()
    (nl / "skin.sg").write_text(Path(SKIN).read_text())
    r = cli("build", nl / "skin.sg", "--out", tmp_path / "out2", "--depfile", tmp_path / "n.d")
    assert r.exit_code == 2 and "control character" in r.output
    assert not (tmp_path / "n.d").exists() and not (tmp_path / "out2").exists()
    # the depfile naming the scene (directly or through a link) would destroy it: refused
    before = scene.read_text()
    link = tmp_path / "link.sg"
    link.symlink_to(scene)
    for target in (scene, link):
        r = cli("build", scene, "--out", tmp_path / "out3", "--depfile", target)
        assert r.exit_code == 2 and "an input of the build" in r.output, r.output
    assert scene.read_text() == before


def test_output_is_the_pack_folder_and_never_replaces_a_users_folder(tmp_path):
    pack = tmp_path / "packs" / "mine"
    r = cli("build", SKIN, "-o", pack, "--quiet")
    assert r.exit_code == 0 and r.output == "" and (pack / "manifest.json").is_file()
    assert cli("build", SKIN, "--output", pack).exit_code == 0      # a pack: replaced
    user = tmp_path / "notes"
    user.mkdir()
    (user / "todo.txt").write_text("keep me")
    for args in (("-o", user), ("--out", tmp_path, "--scene", "skin")):
        if args[0] == "--out":
            (tmp_path / "skin").mkdir()
            (tmp_path / "skin" / "mine.txt").write_text("keep me")
        r = cli("build", SKIN, *args)
        assert r.exit_code == 2 and "not a shadergen pack" in r.output, r.output
    assert (user / "todo.txt").read_text() == "keep me"
    assert (tmp_path / "skin" / "mine.txt").read_text() == "keep me"


def test_material_and_technique_select_what_build_and_validate_work_on(tmp_path):
    glass = EXAMPLES / "glass.sg"
    r = cli("build", glass, "-o", tmp_path / "p", "--material", "window", "--plan", "-q")
    assert r.exit_code == 0, r.output
    plan = json.loads(r.output)
    mats = {v["material"] for v in plan["variants"]}
    assert mats == {"window", "scene"}          # with the pyramid pass it reads
    r = cli("build", glass, "-o", tmp_path / "q", "--technique", "pyramid_downsample", "--plan")
    assert {v["technique"] for v in json.loads(r.output.split("\nwrote")[0])["variants"]} \
        == {"pyramid_downsample"}
    r = cli("build", glass, "-o", tmp_path / "r", "--material", "windoww")
    assert r.exit_code == 2 and "--material windoww" in r.output and "window" in r.output
    r = cli("validate", tmp_path / "p", "--material", "window", "--json")
    if r.exit_code == 0:
        cases = json.loads(r.output)["cases"]
        assert {c["material"] for c in cases} <= {"window", "scene"}
