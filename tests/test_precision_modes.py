"""#16: packs carry the scene's precision mode (shadergen/precision_modes.py, docs/precision.md
"Precision modes"): `build` bakes the mode's defines into every source and records the mode,
its storage, arithmetic and build options in the manifest's "precision" entry; `validate`
runs and judges each mode as the manifest says."""
from __future__ import annotations

import json
import re

import numpy as np
import pytest
from click.testing import CliRunner

from shadergen import precision_modes
from shadergen.cli import main
from shadergen.pack import load_pack
from shadergen.target import targets
from shadergen.testing import require_runner, use_file
from shadergen.validate import validate_pack

SCENE = """material face : skin {
  specular = skin_oily_blinn_phong(small_lobe: 12, big_lobe: 96, f0: 0.028,
                                   intensity: uniform(0.18), light_pos: uniform)
}

scene oily {
  use face
  targets glsl, glsl_es, opencl, vulkan
  resolution = (32, 32)
  precision = MODE
}
"""


def _build(tmp_path, mode: str):
    src = tmp_path / f"{mode}.sg"
    src.write_text(SCENE.replace("MODE", mode))
    out = tmp_path / mode
    r = CliRunner().invoke(main, ["build", str(src), "-o", str(out)])
    assert r.exit_code == 0, r.output
    return out


@pytest.mark.parametrize("mode", ["high", "medium", "fast"])
def test_build_bakes_the_mode_into_the_sources_and_the_manifest(tmp_path, mode):
    out = _build(tmp_path, mode)
    m = json.loads((out / "manifest.json").read_text())
    p = m["precision"]
    assert p["mode"] == mode and p["defines"] == precision_modes.defines(mode)
    assert ("-cl-fast-relaxed-math" in p["build_options"]["opencl"]) == (mode == "fast")
    assert p["arithmetic"]["glsl_es"] == ("float32" if mode != "medium" else
                                          targets()["glsl_es"].options["medium_arithmetic"])
    assert p["arithmetic"]["opencl"] == "float32"
    for v in m["variants"]:
        text = (out / v["file"]).read_text()
        for d in ("SG_FAST", "SG_MEDIUM"):
            assert bool(re.search(rf"^#define {d}$", text, re.M)) == (d in p["defines"]), \
                (v["file"], d)
    assert load_pack(out).precision == mode
    assert {e.variant.precision for e in load_pack(out).entries} == {mode}


def test_a_tampered_precision_entry_is_refused(tmp_path):
    out = _build(tmp_path, "fast")
    mpath = out / "manifest.json"
    m = json.loads(mpath.read_text())
    m["precision"]["build_options"]["opencl"] = ["-cl-std=CL1.2"]   # relaxed math dropped
    mpath.write_text(json.dumps(m))
    r = CliRunner().invoke(main, ["validate", str(out)])
    assert r.exit_code != 0 and "precision entry differs" in r.output, r.output
    m["precision"]["mode"] = "turbo"
    mpath.write_text(json.dumps(m))
    r = CliRunner().invoke(main, ["validate", str(out)])
    assert r.exit_code != 0 and "turbo" in r.output and "high, medium, fast" in r.output


def test_fast_opencl_sources_use_native_functions_and_compile_clean():
    """SG_FAST maps the plain calls to native_* (#undef first: PoCL defines some as macros
    under -cl-fast-relaxed-math, which would warn, and fail under -Werror)."""
    from shadergen.render import render_source
    from shadergen.runners.base import RunRequest, with_defines
    t = targets()["opencl"]
    runner = require_runner(t.runner)
    src = render_source(t, "vec4 a = fetch(x, sg_pixel);\n"
                           "sg_out_r = vec4(sin(a.x), exp(a.y), sqrt(a.z), pow(a.w, 2.5));",
                        "sg_t", textures=["x"], outputs=["r"])
    fast = with_defines(src, precision_modes.defines("fast"))
    x = np.full((2, 2, 4), 0.5, np.float32)
    opts = precision_modes.build_options(t, "fast") + list(t.options["strict_build_options"])
    out = runner.run(RunRequest(fast, "sg_t", (2, 2), {"x": x}, {"x": "nearest"},
                                outputs=["r"], options=opts))["r"][0, 0]
    np.testing.assert_allclose(out, [np.sin(0.5), np.exp(0.5), np.sqrt(0.5), 0.5 ** 2.5],
                               rtol=1e-4)


def test_medium_glsl_es_runs_float16_arithmetic_on_llvmpipe():
    """What ran: llvmpipe (Mesa 22.3) computes an ES shader's mediump floats in float16, so a
    medium GLSL ES pack's figures are float16 arithmetic, not float16 storage alone."""
    from shadergen.render import render_source
    from shadergen.runners.base import RunRequest
    t = targets()["glsl_es"]
    runner = require_runner(t.runner)
    src = render_source(t, "vec4 a = fetch(x, sg_pixel);\n"
                           "sg_out_r = vec4(1.0 + a.x, a.x * 3.0e4 * 3.0e4, 0.0, 0.0);",
                        "sg_t", textures=["x"], outputs=["r"])
    x = np.full((1, 1, 4), 1e-4, np.float32)
    req = lambda d: RunRequest(src, "sg_t", (1, 1), {"x": x}, {"x": "nearest"},  # noqa: E731
                               outputs=["r"], stage=t.stage, defines=d)
    high = runner.run(req([]))["r"][0, 0]
    medium = runner.run(req(precision_modes.defines("medium")))["r"][0, 0]
    assert high[0] == np.float32(1.0001) and high[1] == np.float32(9e4)
    if medium[0] != 1.0:
        pytest.skip(f"this driver runs mediump as highp: {runner.describe()}")
    assert np.isinf(medium[1])      # beyond float16's 65504


def test_validate_judges_each_mode_as_the_manifest_says(tmp_path):
    """medium: inputs and outputs stored as float16, tolerance + 2^-11 (binary16's unit
    roundoff), gated where the arithmetic is float32, reported where it is float16 (GLSL ES);
    fast: reported, not gated."""
    for name in ("glsl", "glsl_es"):
        require_runner(targets()[name].runner)
    rep = validate_pack(load_pack(_build(tmp_path, "medium")), (32, 32),
                        targets=["glsl", "glsl_es"])
    case = rep.cases[0]
    assert all(np.array_equal(a, a.astype(np.float16).astype(np.float32))
               for n, a in case.inputs.items() if n != "specular_map")   # float16 storage
    by = {b.target: b for b in case.backends}
    assert by["glsl"].metrics["specular"].gated and by["glsl"].metrics["specular"].ok
    assert by["glsl"].metrics["specular"].tolerance == pytest.approx(1e-5 + 2.0 ** -11)
    assert not by["glsl_es"].metrics["specular"].gated
    fast = validate_pack(load_pack(_build(tmp_path, "fast")), (32, 32), targets=["glsl"])
    assert not fast.cases[0].backends[0].metrics["specular"].gated


def test_rebuilding_in_another_mode_renders_the_sources_again(tmp_path):
    """The incremental build's variant key holds the mode: a source of a high build is not
    reused for a fast one (buildcache.variant_key)."""
    src = tmp_path / "oily.sg"
    out = tmp_path / "pack"
    for mode in ("high", "fast"):
        src.write_text(SCENE.replace("MODE", mode))
        r = CliRunner().invoke(main, ["build", str(src), "-o", str(out)])
        assert r.exit_code == 0, r.output
    assert "#define SG_FAST" in use_file(out, "face/specular.cl").read_text()
