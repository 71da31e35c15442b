"""`-D [MATERIAL.SLOT.]PARAM=VALUE` on build and validate (shadergen.overrides)."""
from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner

from shadergen import api
from shadergen.cli import main
from shadergen.errors import ShadergenError
from shadergen.testing import EXAMPLES


def cli(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def sources(pack: Path) -> dict[str, bytes]:
    """Every generated file of a pack (the manifest names the source file, so it is left
    out; its parameter values are compared through the plan)."""
    return {str(p.relative_to(pack)): p.read_bytes() for p in sorted(pack.rglob("*"))
            if p.is_file() and p.name != "manifest.json"}


def copy_examples(tmp_path: Path) -> Path:
    d = tmp_path / "src"
    shutil.copytree(EXAMPLES, d, ignore=shutil.ignore_patterns("*.md"))
    return d


@pytest.mark.parametrize("scene, defines, old, new", [
    ("skin", ["face.specular.f0=0.5"], "f0: 0.028", "f0: 0.5"),
    ("skin", ["f0=0.5"], "f0: 0.028", "f0: 0.5"),
    ("skin", ["small_lobe=20", "big_lobe=50"], "small_lobe: 12, big_lobe: 96",
     "small_lobe: 20, big_lobe: 50"),
    # a uniform in the file becomes the constant, as editing it would
    ("skin", ["face.specular.intensity=0.25"], "intensity: uniform(0.18)", "intensity: 0.25"),
    # a unit converts as in the file
    ("skin_extra", ["face_sss_wide.sss.radius=2cm"], "radius: 16mm", "radius: 2cm"),
])
def test_a_define_builds_the_same_sources_as_the_edited_file(tmp_path, scene, defines, old,
                                                             new):
    src = copy_examples(tmp_path)
    a = cli("build", src / f"{scene}.sg", "-o", tmp_path / "a",
            *[x for d in defines for x in ("-D", d)])
    assert a.exit_code == 0, a.output
    text = (src / f"{scene}.sg").read_text()
    assert text.count(old) == 1
    (src / f"{scene}.sg").write_text(text.replace(old, new))
    b = cli("build", src / f"{scene}.sg", "-o", tmp_path / "b")
    assert b.exit_code == 0, b.output
    got, want = sources(tmp_path / "a"), sources(tmp_path / "b")
    assert got and got == want
    plain = api.build_scene(EXAMPLES / f"{scene}.sg", output=tmp_path / "c")
    edited = api.build_scene(src / f"{scene}.sg", output=tmp_path / "d")
    over = api.build_scene(EXAMPLES / f"{scene}.sg", output=tmp_path / "e", defines=defines)
    key = [(v.material, v.slot, {n: (p.value, p.uniform) for n, p in v.params.items()})
           for v in edited.plan.variants]
    assert key == [(v.material, v.slot, {n: (p.value, p.uniform) for n, p in v.params.items()})
                   for v in over.plan.variants]
    assert key != [(v.material, v.slot,
                    {n: (p.value, p.uniform) for n, p in v.params.items()})
                   for v in plain.plan.variants]


def test_a_bare_param_applies_to_every_use_that_has_it(tmp_path):
    built = api.build_scene(EXAMPLES / "skin_extra.sg", output=tmp_path / "p",
                            defines=["world_per_mm=0.05"])
    having = [v for v in built.plan.variants if "world_per_mm" in v.params]
    assert len({v.material for v in having}) >= 2
    assert all(v.params["world_per_mm"].value == 0.05 and not v.params["world_per_mm"].uniform
               for v in having)


def test_the_later_define_wins(tmp_path):
    built = api.build_scene(EXAMPLES / "skin.sg", output=tmp_path / "p",
                            defines=["f0=0.5", "face.specular.f0=0.25"])
    assert {v.params["f0"].value for v in built.plan.variants} == {0.25}


@pytest.mark.parametrize("define, message", [
    ("face.specular.f0=7", "<command line>:1:21: error: -D face.specular.f0=7: parameter 'f0' "
                           "of skin_oily_blinn_phong is out of range: 7"),
    ("f0=7", "-D f0=7: parameter 'f0' of skin_oily_blinn_phong is out of range: 7"),
    ("f0=(1, 2)", "-D f0=(1, 2): parameter 'f0'"),
    ("f0=3mm", "-D f0=3mm:"),
    ("f0=#ff0000", "-D f0=#ff0000: parameter 'f0'"),
    ("f0=uniform(0.1)", "-D gives a constant"),
    ("f0=rr", "unknown name 'rr'"),
    ("f0=\"x\"", "a string is never a parameter value"),
    ("f0=(1,", "VALUE is not a DSL value"),
    ("f0=", "VALUE is empty"),
    ("f0", "expected KEY=VALUE"),
    ("face.f0=1", "'face.f0' is not PARAM or MATERIAL.SLOT.PARAM"),
    ("nope=1", "no technique use of scene 'skin' has a parameter 'nope'"),
    ("skin.specular.f0=0.1", "scene 'skin' uses no material 'skin'"),
    ("face.sss.f0=0.1", "material 'face' has no slot 'sss'"),
    ("face.specular.nope=0.1", "has no parameter 'nope'"),
])
def test_a_bad_define_is_a_located_error_with_exit_2(tmp_path, define, message):
    r = cli("build", EXAMPLES / "skin.sg", "-o", tmp_path / "p", "-D", define)
    assert r.exit_code == 2, r.output
    assert message in r.output
    assert f"-D {define}" in r.output
    assert not (tmp_path / "p").exists()
    with pytest.raises(ShadergenError) as e:
        api.build_scene(EXAMPLES / "skin.sg", output=tmp_path / "p", defines=[define])
    assert e.value.diagnostics[0].span.file == "<command line>"


def test_the_range_hint_names_the_range(tmp_path):
    r = cli("build", EXAMPLES / "skin.sg", "-o", tmp_path / "p", "-D", "face.specular.f0=7")
    assert "allowed range is [0, 1]" in r.output
    assert "  -D face.specular.f0=7\n" in r.output             # the argument, with a caret


def test_validate_checks_defines_and_refuses_them_on_a_pack(tmp_path):
    r = cli("validate", EXAMPLES / "skin.sg", "-D", "face.specular.f0=7")
    assert r.exit_code == 2 and "-D face.specular.f0=7:" in r.output
    r = cli("validate", EXAMPLES / "skin.sg", "-D", "nope=1")
    assert r.exit_code == 2 and "no technique use" in r.output
    assert cli("build", EXAMPLES / "skin.sg", "-o", tmp_path / "p").exit_code == 0
    r = cli("validate", tmp_path / "p", "-D", "f0=0.5")
    assert r.exit_code == 2 and "-D applies to a .sg SOURCE" in r.output


def test_validate_uses_the_overridden_value(monkeypatch):
    import shadergen.validate as val
    seen = {}

    def fake(pack, *a, **k):
        seen["f0"] = {e.variant.params["f0"].value for e in pack.entries}
        raise SystemExit(0)
    monkeypatch.setattr(val, "validate_pack", fake)
    cli("validate", EXAMPLES / "skin.sg", "-D", "f0=0.5", "--no-progress")
    assert seen["f0"] == {0.5}
