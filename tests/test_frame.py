"""The frame graph (shadergen/frame.py), the manifest schema and frame validation
(shadergen/frame_validate.py): chained passes, culling, located wiring errors, planted faults."""
from __future__ import annotations

import dataclasses
import re
import json
from pathlib import Path

import jsonschema
import pytest

import shadergen.frame as frame_mod
from shadergen import api
from shadergen.catalog import techniques
from shadergen.dsl.checker import check_file
from shadergen.errors import ShadergenError
from shadergen.frame import build_frame
from shadergen.frame_validate import validate_frame
from shadergen.pack import build_pack, load_pack
from shadergen.plan import make_plan
from shadergen.runners import can_start

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
SCHEMA = json.loads((ROOT / "shadergen" / "schema" / "manifest.schema.json").read_text())

CHAIN = """\
material win : translucent {
  transparency = translucency_lerp(translucency: 0.8)
}
material refl : water {
  reflection_encode = water_rgbm_encode(range: 8)
  reflection_decode = water_rgbm_decode(range: 8)
}
material unused : glass {
  refraction = refraction_masked()
}
scene chain {
  use win, refl, unused
  targets glsl, opencl
  resolution = (64, 64)
  output glass = win.transparency.color
  output sky = refl.reflection_decode.hdr
}
"""


def _scene(tmp_path: Path, text: str = CHAIN):
    f = tmp_path / "chain.sg"
    f.write_text(text)
    return check_file(str(f)).scenes[0]


def test_passes_are_chained_ordered_and_culled(tmp_path):
    f = build_frame(_scene(tmp_path))
    ids = [p.id for p in f.passes]
    assert ids.index("scene.pyramid[1]") < ids.index("scene.pyramid[2]") < \
        ids.index("scene.pyramid[3]") < ids.index("win.transparency")
    assert ids.index("refl.reflection_encode") < ids.index("refl.reflection_decode")
    win = next(p for p in f.passes if p.id == "win.transparency")
    assert win.reads["level2"] == "scene.pyramid[2].level"
    assert next(p for p in f.passes if p.id == "scene.pyramid[3]").scale == 0.125
    decode = next(p for p in f.passes if p.id == "refl.reflection_decode")
    assert decode.reads["rgbm"] == "refl.reflection_encode.rgbm"
    assert f.resources["refl.reflection_encode.rgbm"].format == "unorm8"
    assert [c[0] for c in f.culled] == ["unused.refraction"]
    assert "no frame output reads" in f.culled[0][1]
    # the culled pass reaches neither the plan nor the pack
    plan = make_plan(_scene(tmp_path))
    assert not [v for v in plan.variants if v.material == "unused"]


def test_a_scene_without_outputs_has_no_frame_and_keeps_every_variant(tmp_path):
    text = CHAIN.replace("  output glass = win.transparency.color\n", "").replace(
        "  output sky = refl.reflection_decode.hdr\n", "")
    scene = _scene(tmp_path, text)
    assert build_frame(scene) is None
    assert {v.material for v in make_plan(scene).variants} >= {"unused", "win", "refl"}


@pytest.mark.parametrize("line, message", [
    ("output x = nobody.transparency.color", "does not use"),
    ("output x = win.colour.color", "has no slot 'colour'"),
    ("output x = win.transparency.colr", "has no output 'colr'"),
    ("output glass = refl.reflection_decode.hdr", "declared twice"),
])
def test_frame_output_errors_are_located(tmp_path, line, message):
    text = CHAIN.replace("  resolution = (64, 64)\n", f"  resolution = (64, 64)\n  {line}\n")
    with pytest.raises(ShadergenError) as e:
        _scene(tmp_path, text)
    assert message in str(e.value) and re.search(r"chain.sg:1[56]:\d+: error", str(e.value))


def _patched(monkeypatch, **changes):
    """The catalogue the frame reads, with technique fields replaced (name -> fn(t) -> t)."""
    cat = dict(techniques())
    for name, fn in changes.items():
        cat[name] = fn(cat[name])
    monkeypatch.setattr(frame_mod, "techniques", lambda: cat)


def _with_input(t, name, **kw):
    return dataclasses.replace(t, inputs={**t.inputs, name: dataclasses.replace(t.inputs[name], **kw)})


def _with_output(t, name, **kw):
    return dataclasses.replace(t, outputs={**t.outputs,
                                           name: dataclasses.replace(t.outputs[name], **kw)})


@pytest.mark.parametrize("changes, message", [
    ({"translucency_lerp": lambda t: _with_input(t, "level1", format="unorm8")},
     "a float16 resource, but translucency_lerp declares it unorm8"),
    ({"translucency_lerp": lambda t: _with_input(t, "level2", scale=0.5)},
     "at scale 0.25 of the frame"),
    ({"water_rgbm_decode": lambda t: _with_output(t, "hdr", provides="water_reflection_hdr")},
     "in a cycle: refl.reflection_"),
])
def test_wiring_errors_are_located_exit_2(tmp_path, monkeypatch, changes, message):
    scene = _scene(tmp_path)
    _patched(monkeypatch, **changes)
    with pytest.raises(ShadergenError) as e:
        build_frame(scene)
    assert message in str(e.value), str(e.value)
    assert e.value.exit_code == 2 and "chain.sg:" in str(e.value)


@pytest.mark.parametrize("scene", sorted(p.name for p in EXAMPLES.glob("*.sg")))
def test_every_manifest_a_build_writes_validates_against_the_schema(tmp_path, scene):
    folder = api.build(EXAMPLES / scene, output=tmp_path / "pack")
    manifest = json.loads((folder / "manifest.json").read_text())
    jsonschema.validate(manifest, SCHEMA)
    for path in manifest["support"]:
        assert (folder / path).is_file()
    if scene == "frame.sg":
        assert manifest["frame"]["culled"] == [
            {"pass": "mirror_ball.reflection", "why": "no frame output reads what it writes (color)"}]
        assert not (folder / "mirror_ball").exists()


def test_the_schema_rejects_a_manifest_without_its_bindings(tmp_path):
    folder = api.build(EXAMPLES / "frame.sg", output=tmp_path / "pack")
    manifest = json.loads((folder / "manifest.json").read_text())
    del manifest["variants"][0]["interface"]["textures"]
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(manifest, SCHEMA)


def _targets():
    return [t for t in ("glsl", "opencl") if can_start(t)]


def test_the_frame_validates_chained_and_its_errors_grow_where_storage_rounds(tmp_path):
    if not _targets():
        pytest.skip("skipped: neither glsl nor opencl can start here")
    pack = build_pack(make_plan(_scene(tmp_path)))
    report = validate_frame(pack, targets=_targets())
    assert report.ok, json.dumps(report.to_json(), indent=1)[:2000]
    by = {r.name: r for r in report.resources}
    sky = by["refl.reflection_decode.hdr"]
    for t in report.ran:
        # the RGBM8 buffer rounds: some code lands one step (1/255) from the reference
        # chain's, and the chained decode errs more than the isolated one, within the bound
        assert sky.input_error[t] == pytest.approx(1 / 255, rel=1e-3)
        assert sky.chained[t].max_abs > 10 * sky.isolated[t].max_abs
        assert sky.chained[t].max_abs <= sky.tolerance + sky.gain * sky.input_error[t]
    assert by["scene.pyramid[3].level"].chain == ["scene.pyramid[2].level",
                                                  "scene.pyramid[1].level"]


def test_a_shader_reading_the_wrong_pyramid_level_fails_frame_validation(tmp_path):
    if not _targets():
        pytest.skip("skipped: neither glsl nor opencl can start here")
    (tmp_path / "chain.sg").write_text(CHAIN)
    folder = api.build(tmp_path / "chain.sg", output=tmp_path / "pack")
    manifest = json.loads((folder / "manifest.json").read_text())
    for f in {folder / v["file"] for v in manifest["variants"]    # the body reads level2
              if v["material"] == "win" and not v["file"].endswith(".spv")}:   # for level1
        src = f.read_text()
        start = src.index("{", src.index("void main" if "void main" in src else "__kernel"))
        f.write_text(src[:start] + src[start:].replace("level1", "level2"))
    report = validate_frame(load_pack(folder), targets=_targets())
    assert all(s == "ok" for s in report.backends.values()), report.backends
    win = next(r for r in report.resources if r.name == "win.transparency.color")
    assert not report.ok and not any(m.ok for m in win.isolated.values())


@pytest.mark.slow          # the whole example frame chained: ~40 s of a 2-core run
def test_cli_validates_the_example_frame_and_refuses_a_scene_without_one(tmp_path):
    import subprocess
    import sys

    def sg(*args):
        return subprocess.run([sys.executable, "-m", "shadergen", *args], cwd=ROOT,
                              capture_output=True, text=True, timeout=600)
    if not _targets():
        pytest.skip("skipped: neither glsl nor opencl can start here")
    r = sg("validate", "examples/frame.sg", "--frame", "--size", "64x64", "--report",
           str(tmp_path / "rep"))
    assert r.returncode == 0, r.stdout + r.stderr
    assert "frame validation passed: scene frame, 64x64" in r.stdout
    assert "**sea.surface.color** (output `sea`)" in r.stdout
    page = (tmp_path / "rep" / "frame.html").read_text()
    data = json.loads((tmp_path / "rep" / "frame.json").read_text())
    imgs = re.findall(r'<img src="([^"]+)"', page)   # one picture per resource, on disk
    assert len(imgs) == len(data["resources"]) == len(set(imgs))
    assert all((tmp_path / "rep" / i).is_file() for i in imgs)
    r = sg("validate", "examples/glass.sg", "--frame")
    assert r.returncode == 2 and "declares no frame outputs" in r.stderr


def test_the_api_validates_a_frame_and_a_selection_drops_the_frame(tmp_path):
    if not _targets():
        pytest.skip("skipped: neither glsl nor opencl can start here")
    (tmp_path / "chain.sg").write_text(CHAIN)
    report = api.validate_file(tmp_path / "chain.sg", backends=_targets(), frame=True,
                               defines=["win.transparency.translucency=0.5"])
    assert report.ok and {r.name for r in report.resources} >= {"refl.reflection_decode.hdr"}
    built = api.build_scene(tmp_path / "chain.sg", output=tmp_path / "part", materials=["win"])
    assert "frame" not in json.loads((built.folder / "manifest.json").read_text())
    assert any("frame is not in the pack" in n for n in built.plan.notes)


def test_a_pack_on_disk_validates_its_frame_and_sizes_must_fit_the_pyramid(tmp_path):
    if not _targets():
        pytest.skip("skipped: neither glsl nor opencl can start here")
    (tmp_path / "chain.sg").write_text(CHAIN)
    folder = api.build(tmp_path / "chain.sg", output=tmp_path / "pack")
    manifest = json.loads((folder / "manifest.json").read_text())
    assert manifest["frame"]["size_multiple"] == 8          # the pyramid's 1/8 level
    # the manifest's reads come back in sorted order; binding follows the declaration
    report = validate_frame(load_pack(folder), targets=_targets())
    assert report.ok, json.dumps(report.to_json(), indent=1)[:2000]
    with pytest.raises(ShadergenError) as e:
        validate_frame(load_pack(folder), (60, 64), _targets())
    assert e.value.exit_code == 2 and "--size 64x64" in str(e.value)
