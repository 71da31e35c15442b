"""`shadergen inspect PACK [--json]`, and the API's build / inspect / exceptions."""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest
from click.testing import CliRunner

import shadergen
from shadergen.cli import main
from shadergen.testing import EXAMPLES, use_file


def cli(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


@pytest.fixture(scope="module")
def packs(tmp_path_factory) -> dict[str, Path]:
    out = tmp_path_factory.mktemp("packs")
    built = {}
    for scene in ("skin", "glass"):
        r = cli("build", EXAMPLES / f"{scene}.sg", "--out", out)
        assert r.exit_code == 0, r.output
        built[scene] = out / scene
    return built


def inspect_json(path) -> dict:
    r = cli("inspect", path, "--json")
    assert r.exit_code == 0, r.output
    return json.loads(r.stdout)


def test_json_describes_every_program_with_its_bindings(packs):
    info = inspect_json(packs["skin"])
    manifest = json.loads((packs["skin"] / "manifest.json").read_text())
    assert list(info) == sorted(info)            # stable keys, sorted
    assert info["scene"] == "skin" and info["resolution"] == [128, 128]
    assert info["targets"] == ["glsl", "glsl_es", "opencl", "vulkan"]
    assert [p["file"] for p in info["programs"]] == [v["file"] for v in manifest["variants"]]
    by_target = {p["target"]: p for p in info["programs"]}
    assert by_target["glsl"]["stage"] == "frag" and by_target["opencl"]["stage"] == "kernel"
    p = by_target["glsl"]
    assert (p["material"], p["slot"], p["technique"]) == ("face", "specular",
                                                           "skin_oily_blinn_phong")
    assert {t["name"]: t["format"] for t in p["textures"]}["specular_map"] == "unorm8"
    assert all(t["filter"] in ("nearest", "linear") for t in p["textures"])
    u = {u["name"]: u for u in p["uniforms"]}
    assert u["u_intensity"]["type"] == "float" and u["u_intensity"]["value"] == 0.18
    assert u["u_intensity"]["range"] == [0, 4]
    assert u["u_light_pos"]["unit"] == "m"
    assert {c["name"]: c["value"] for c in p["constants"]}["f0"] == 0.028
    assert p["outputs"] == [{"name": "specular", "channels": 4}]
    assert info["graph"] == [] and all(p["requires"] == [] for p in info["programs"])
    assert info["bytes"] == sum(p["bytes"] for p in info["programs"])


def test_sizes_and_hashes_are_those_of_the_files(packs):
    for folder in packs.values():
        info = inspect_json(folder / "manifest.json")          # the manifest path works too
        for p in info["programs"]:
            data = (folder / p["file"]).read_bytes()
            assert p["bytes"] == len(data)
            assert p["sha256"] == hashlib.sha256(data).hexdigest() == p["manifest_sha256"]
            assert p["modified"] is False


def test_the_pyramid_pass_appears_in_the_graph(packs):
    info = inspect_json(packs["glass"])
    edges = {(tuple(e["from"]), e["technique"], e["to"]) for e in info["graph"]}
    assert edges == {(("scene.pyramid",), "pyramid_downsample", to)
                     for to in ("chrome.reflection", "window.transparency",
                                "frosted_window.transparency", "frosted.transparency")}
    readers = {p["technique"] for p in info["programs"] if p["requires"]}
    assert readers == {"reflection_spheremap", "glass_fresnel", "translucency_lerp"}


def test_text_view(packs):
    r = cli("inspect", packs["skin"])
    assert r.exit_code == 0, r.output
    text = r.stdout
    assert "scene       skin" in text and "128x128" in text
    assert "targets     glsl, glsl_es, opencl" in text
    assert "face.specular  skin_oily_blinn_phong" in text
    for p in inspect_json(packs["skin"])["programs"]:
        line = next(ln for ln in text.splitlines() if p["file"] in ln)
        assert p["sha256"][:16] in line and p["sha256"] not in line
        assert f"{p['bytes']} B" in line and p["stage"] in line
    assert "u_intensity" in text and "[0, 4]" in text and "unorm8" in text
    assert "no graph recorded" in text
    glass = cli("inspect", packs["glass"]).stdout
    assert "no graph recorded" not in glass
    assert any("scene.pyramid" in ln and "->" in ln and "chrome.reflection" in ln
               for ln in glass.splitlines())


def test_an_edited_source_is_reported(packs, tmp_path):
    import shutil
    copy = tmp_path / "skin"
    shutil.copytree(packs["skin"], copy)
    f = use_file(copy, "face/specular.frag")
    f.write_text(f.read_text() + "// edited\n")
    p = next(p for p in inspect_json(copy)["programs"] if p["file"] == f.relative_to(copy).as_posix())
    assert p["modified"] and p["sha256"] == hashlib.sha256(f.read_bytes()).hexdigest()
    assert "MODIFIED" in cli("inspect", copy).stdout


@pytest.mark.parametrize("case", ["empty_folder", "missing", "not_a_manifest"])
def test_a_non_pack_is_a_located_error_exit_2(tmp_path, case):
    path = {"empty_folder": tmp_path, "missing": tmp_path / "nope",
            "not_a_manifest": EXAMPLES / "skin.sg"}[case]
    r = cli("inspect", path)
    assert r.exit_code == 2
    assert "Traceback" not in r.output
    assert str(path) in r.stderr and "error" in r.stderr
    j = cli("inspect", path, "--json")
    assert j.exit_code == 2 and json.loads(j.stdout)["diagnostics"][0]["code"] == "E-pack"


def test_a_tampered_manifest_is_refused(packs, tmp_path):
    import shutil
    copy = tmp_path / "skin"
    shutil.copytree(packs["skin"], copy)
    m = json.loads((copy / "manifest.json").read_text())
    m["variants"][0]["entry"] = "main"
    (copy / "manifest.json").write_text(json.dumps(m))
    r = cli("inspect", copy)
    assert r.exit_code == 2 and "manifest.json" in r.stderr and "entry" in r.stderr


def test_api_build_and_inspect_round_trip(tmp_path):
    dep = tmp_path / "glass.d"
    pack = shadergen.build(EXAMPLES / "glass.sg", out_dir=tmp_path / "out", targets=["opencl"],
                           depfile=dep)
    assert pack == tmp_path / "out" / "glass" and (pack / "manifest.json").is_file()
    assert dep.read_text().startswith(str(pack / "manifest.json") + ":")
    assert "technique.toml" in dep.read_text()
    info = shadergen.inspect(pack)
    assert info == inspect_json(pack)            # the API gives what --json prints
    assert info["targets"] == ["opencl"] and info["scene"] == "glass"
    assert any(e["technique"] == "pyramid_downsample" for e in info["graph"])
    again = shadergen.build(str(EXAMPLES / "skin.sg"), str(tmp_path / "out"), scene="skin")
    assert shadergen.inspect(again / "manifest.json")["scene"] == "skin"


def test_api_build_refuses_like_the_cli(tmp_path):
    with pytest.raises(shadergen.ShadergenError) as e:
        shadergen.build(EXAMPLES / "skin.sg", tmp_path, targets=["nope"])
    assert e.value.exit_code == 2 and "nope" in str(e.value)
    src = tmp_path / "s.sg"
    src.write_text((EXAMPLES / "skin.sg").read_text())
    with pytest.raises(shadergen.ShadergenError, match="an input of the build"):
        shadergen.build(src, tmp_path / "out", depfile=src)
    assert src.read_text() == (EXAMPLES / "skin.sg").read_text()
    assert not (tmp_path / "out").exists()                 # refused before anything is written
    with pytest.raises(shadergen.ShadergenError):
        shadergen.inspect(tmp_path)


def test_the_exceptions_are_importable_from_shadergen():
    from shadergen import BackendUnavailable, CompileError, ShadergenError, build, inspect
    from shadergen.errors import ShadergenError as E
    from shadergen.runners.base import BackendUnavailable as B, CompileError as C
    assert (ShadergenError, BackendUnavailable, CompileError) == (E, B, C)
    assert {"build", "inspect", "ShadergenError", "BackendUnavailable",
            "CompileError"} <= set(shadergen.__all__)
    assert callable(build) and callable(inspect)
    assert issubclass(ShadergenError, Exception)
