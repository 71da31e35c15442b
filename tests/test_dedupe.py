"""Two uses that make byte-identical programs share one file (docs/pack.md, "One file per
program"): a program's text depends only on its technique and parameters, never on the
material using it, and the manifest points every use at the one file."""
from __future__ import annotations

import json

from click.testing import CliRunner

from shadergen.cli import main
from shadergen.dsl import check_source
from shadergen.pack import load_pack
from shadergen.plan import make_plan
from shadergen.render import render_variant

SCENE = """
material a : skin {
  specular = skin_oily_blinn_phong(big_lobe: 80, intensity: uniform(0.2), light_pos: uniform)
}
material b : skin {
  specular = skin_oily_blinn_phong(big_lobe: 80, intensity: uniform(0.7), light_pos: uniform)
}
material c : skin {
  specular = skin_oily_blinn_phong(big_lobe: 81, intensity: uniform(0.2), light_pos: uniform)
}
scene s {
  use a, b, c
  targets glsl, opencl
  resolution = (16, 16)
}
"""


def _build(tmp_path):
    src = tmp_path / "s.sg"
    src.write_text(SCENE)
    r = CliRunner().invoke(main, ["build", str(src), "-o", str(tmp_path / "pack"), "-q"])
    assert r.exit_code == 0, r.output
    return tmp_path / "pack"


def test_same_technique_and_parameters_one_file_two_manifest_entries(tmp_path, monkeypatch):
    monkeypatch.setenv("SHADERGEN_CACHE_DIR", str(tmp_path / "cache"))
    pack = _build(tmp_path)
    m = json.loads((pack / "manifest.json").read_text())
    by_use = {(v["material"], v["target"]): v for v in m["variants"]}
    assert len(m["variants"]) == 6
    for t in ("glsl", "opencl"):
        a, b, c = (by_use[(x, t)] for x in "abc")
        assert a["file"] == b["file"] and a["entry"] == b["entry"]      # shared
        assert c["file"] != a["file"]                                    # a parameter changed
        # each use keeps its own uniform default
        assert [u["default"] for u in a["uniforms"] if u["name"] == "u_intensity"] == [0.2]
        assert [u["default"] for u in b["uniforms"] if u["name"] == "u_intensity"] == [0.7]
    sources = sorted(p.relative_to(pack).as_posix() for p in pack.rglob("*")
                     if p.is_file() and p.name != "manifest.json" and
                     not p.name.startswith("sg_fullscreen"))
    assert len(sources) == 4, sources            # 2 programs x 2 targets, not 3 x 2
    assert all(p.startswith("skin_oily_blinn_phong/") for p in sources)
    for p in sources:
        text = (pack / p).read_text()
        assert "'a'" not in text and "'b'" not in text and "_a_" not in text


def test_the_shared_text_is_what_each_use_renders_alone():
    """Sharing is sound: rendering every use on its own gives the shared bytes."""
    plan = make_plan(check_source(SCENE, "s.sg").scene(None))
    by_file: dict[str, set[str]] = {}
    for v in plan.variants:
        by_file.setdefault(v.file, set()).add(render_variant(v))
    assert len(by_file) == 4 and all(len(texts) == 1 for texts in by_file.values())


def test_a_pack_with_shared_files_loads_every_use(tmp_path, monkeypatch):
    monkeypatch.setenv("SHADERGEN_CACHE_DIR", str(tmp_path / "cache"))
    loaded = load_pack(_build(tmp_path))
    uses = sorted((e.variant.material, e.variant.target.name) for e in loaded.entries)
    assert uses == sorted((x, t) for x in "abc" for t in ("glsl", "opencl"))
    a, b = (next(e for e in loaded.entries if e.variant.material == x and
                 e.variant.target.name == "glsl") for x in "ab")
    assert a.source == b.source and a.variant.file == b.variant.file


def test_two_programs_that_would_share_a_name_are_refused(monkeypatch):
    """A hash collision (forced: no hash digits at all) is a located internal error, never
    one program written over another."""
    import pytest

    from shadergen import plan as plan_mod
    from shadergen.errors import ShadergenError
    from shadergen.pack import build_pack
    monkeypatch.setattr(plan_mod, "SPEC_HASH_CHARS", 0)
    p = make_plan(check_source(SCENE, "s.sg").scene(None))
    with pytest.raises(ShadergenError) as e:
        build_pack(p)
    d = e.value.diagnostics[0]
    assert d.code == "E-program-name" and d.span is not None and d.span.line == 9
