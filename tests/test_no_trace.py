"""A feature no material uses leaves no trace in any output (#14), one test per category:
techniques, targets, scene passes, tables, uniforms, prelude helpers, the exact-filter path.
Each builds a scene that lacks the feature and one that has it, so the check can fail."""
from __future__ import annotations

from pathlib import Path

import pytest
from click.testing import CliRunner

from shadergen.cli import main
from shadergen.testing import EXAMPLES

SKIN = EXAMPLES / "skin.sg"


@pytest.fixture(autouse=True)
def own_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("SHADERGEN_CACHE_DIR", str(tmp_path / "cache"))


def pack(tmp_path: Path, scene: Path | str, name: str, *extra) -> str:
    """Every file of the built pack, manifest included, as one text."""
    if isinstance(scene, str):
        f = tmp_path / f"{name}.sg"
        f.write_text(scene)
        scene = f
    out = tmp_path / name
    r = CliRunner().invoke(main, ["build", str(scene), "-o", str(out), "-q", *extra])
    assert r.exit_code == 0, r.output
    return "\n".join(p.read_bytes().decode("utf-8", "ignore")   # SPIR-V too
                     for p in sorted(out.rglob("*")) if p.is_file())


def test_an_unused_technique(tmp_path):
    assert "jitter" not in pack(tmp_path, SKIN, "skin").lower()
    assert "jitter_disk_blur" in pack(tmp_path, EXAMPLES / "jitter_shadows.sg", "jitter")


def test_an_unasked_target(tmp_path):
    text = SKIN.read_text().replace("targets glsl, glsl_es, opencl", "targets glsl")
    only = pack(tmp_path, text, "glsl_only")
    assert "__kernel" not in only and '"opencl"' not in only and "OpenCL C 1.2" not in only
    assert not list((tmp_path / "glsl_only").rglob("*.cl"))
    assert "__kernel" in pack(tmp_path, SKIN, "all")


def test_an_unrequired_scene_pass(tmp_path):
    assert "pyramid_downsample" not in pack(tmp_path, SKIN, "skin")
    assert "pyramid_downsample" in pack(tmp_path, EXAMPLES / "glass.sg", "glass")


def test_an_unused_table(tmp_path):
    # the Poisson disc constants of jitter_disk_blur(poisson: true) appear only where asked
    from shadergen.tables.jitter import jitter_disk
    first_tap = jitter_disk(12, "poisson")[0]
    assert first_tap.split("(")[1].split(",")[0] not in pack(tmp_path, SKIN, "skin")
    assert first_tap in pack(tmp_path, EXAMPLES / "jitter_shadows.sg", "jitter")


def test_a_parameter_folded_into_a_constant_is_no_uniform(tmp_path):
    uniform = pack(tmp_path, SKIN, "uniform")
    assert "u_intensity" in uniform
    folded = pack(tmp_path, SKIN.read_text().replace("intensity: uniform(0.18)",
                                                      "intensity: 0.18"), "folded")
    assert "u_intensity" not in folded


def test_an_unused_prelude_helper(tmp_path):
    text = pack(tmp_path, SKIN, "skin")
    for helper in ("int idiv(", "int imod(", "#define ddx", "#define atan2", "sg_hermite"):
        assert helper not in text, helper


def test_the_exact_filter_path_only_where_a_technique_filters(tmp_path):
    assert "SG_EXACT_FILTERING" not in pack(tmp_path, SKIN, "skin")
    assert "SG_EXACT_FILTERING" in pack(tmp_path, EXAMPLES / "glass.sg", "glass")
