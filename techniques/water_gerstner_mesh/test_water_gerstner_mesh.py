"""water_gerstner_mesh (catalogue section 7, seed slides 79-84): the geometry pass end to end
-- per vertex, per pixel through the visibility buffer, GL's own raster under a pitched and
rolled camera -- and planted errors in the vertex program (a wrong wave phase, a swapped
tangent) that validation must catch. Per-vertex validation on every target is also
tests/test_catalogue.py's."""
from __future__ import annotations

import re

import numpy as np
import pytest

from shadergen import api, geometry
from shadergen.catalog import techniques
from shadergen.geometry_validate import MAX_SILHOUETTE_SHARE, validate_geometry
from shadergen.render import render_variant
from shadergen.target import targets
from shadergen.techniques.water_gerstner_mesh import reference as ref
from shadergen.testing import require_runner

T = techniques()["water_gerstner_mesh"]
DEFAULTS = {n: p.default for n, p in T.params.items()}
VERTEX_TARGETS = sorted(n for n, t in targets().items() if t.emits(T.name))


def test_vertex_form_only_where_a_vertex_entry_exists():
    assert VERTEX_TARGETS == ["glsl", "glsl_es", "opencl"]
    assert not targets()["vulkan"].emits(T.name) and not targets()["cpp"].emits(T.name)
    # the parameters are water_gerstner's own declaration, not a copy
    assert T.params == techniques()["water_gerstner"].params


def test_reference_is_water_gerstner_plus_an_orthonormal_tangent_frame():
    g = api.default_inputs(T.name, size=(24, 16))
    mesh = ref.water_gerstner_mesh({"grid": g["grid"]}, DEFAULTS)
    full = api.run_reference("water_gerstner", {"grid": g["grid"]}, DEFAULTS)
    assert np.array_equal(mesh["position"], full["position"])
    assert np.array_equal(mesh["normal"], full["normal"])
    n, t = mesh["normal"][..., :3], mesh["tangent"][..., :3]
    assert np.allclose(np.sum(n * t, -1), 0.0, atol=1e-12)
    assert np.allclose(np.linalg.norm(t, axis=-1), 1.0)
    # the tangent's bound in technique.toml: the normal's 2.5e-5 (water_gerstner's reason)
    # times (1 + |n_x|) / sqrt(1 - n_x^2) over the validation grid (48 x 32, the defaults),
    # plus 2 ULP of the normalization, within the declared tolerance
    g = api.default_inputs(T.name, size=(48, 32))
    nx = ref.water_gerstner_mesh({"grid": g["grid"]}, DEFAULTS)["normal"][..., 0]
    factor = np.max((1.0 + np.abs(nx)) / np.sqrt(1.0 - nx ** 2))
    assert 2.0 < factor < 2.2
    assert factor * 2.5e-5 + 2.4e-7 <= T.tolerance.max_abs


def test_visibility_buffer_samples_the_pixel_centres():
    """The reference's rasterization: interpolating the clip positions with a pixel's
    perspective-correct barycentrics lands on that pixel's centre, and the depth test keeps
    the nearest surface (no covered pixel has a nearer triangle covering its centre)."""
    g = api.default_inputs(T.name, size=(48, 32))
    p = ref.water_gerstner_mesh({"grid": g["grid"]}, DEFAULTS)["position"]
    size = (96, 72)
    clip = geometry.clip_positions(p, geometry.View().model_view_proj(size))
    tris = geometry.grid_mesh(48, 32)
    vis = geometry.rasterize(clip, tris, size)
    assert vis.covered.mean() > 0.5                      # the sea fills most of the view
    c = geometry.interpolate(vis, clip.reshape(32, 48, 4))
    cov = vis.covered
    c = c[cov]
    ys, xs = (np.mgrid[0:size[1], 0:size[0]] + 0.5)[:, cov]
    assert np.abs((c[:, 0] / c[:, 3] + 1.0) * 0.5 * size[0] - xs).max() < 1e-9
    assert np.abs((c[:, 1] / c[:, 3] + 1.0) * 0.5 * size[1] - ys).max() < 1e-9
    assert np.allclose(vis.bary[cov].sum(-1), 1.0) and vis.bary[cov].min() >= 0.0
    # painting in reverse order gives the same picture: the depth test, not the draw order
    rev = geometry.rasterize(clip, tris[::-1], size)
    assert np.array_equal(rev.covered, cov)
    # the same triangle, but for samples exactly on a shared edge (either one may take them)
    assert np.mean(len(tris) - 1 - rev.tri[cov] == vis.tri[cov]) > 0.99


def test_the_camera_is_pitched_and_rolled():
    cam = geometry.View().cam
    yaw, pitch, roll = cam.angles()
    assert pitch < -0.2                             # looking down at the sea
    assert abs(roll) > 0.2                          # the horizon tilted: rolled
    # the grid's z (up) is the world's y (up) under the model matrix
    assert np.allclose(geometry.GRID_TO_WORLD @ [0.0, 0.0, 1.0, 0.0], [0.0, 1.0, 0.0, 0.0])


@pytest.mark.parametrize("size", [(512, 384)])
def test_geometry_pass_validates_on_every_backend(size):
    for b in sorted(targets()):
        require_runner(targets()[b].runner)
    rep = validate_geometry(T.name, size=size)
    assert rep.ok, rep.table()
    stages = {(r.stage, r.backend) for r in rep.rows}
    for b in VERTEX_TARGETS:
        assert ("vertex", b) in stages and ("pixel", b) in stages
    assert ("raster", "glsl") in stages and ("raster", "glsl_es") in stages
    assert ("pixel", "vulkan") in stages
    assert rep.silhouette_share <= MAX_SILHOUETTE_SHARE


def _planted(target: str, old: str, new: str) -> str:
    src = render_variant(api._variant(T.name, target, {}))
    assert old in src, old
    return src.replace(old, new, 1)


def _spelled(target: str, glsl: str) -> str:
    """A GL-spelled snippet as the target spells it (OpenCL: f literals, (float3) casts)."""
    if target != "opencl":
        return glsl
    return re.sub(r"vec3\(([^()]*)\)", r"((float3)(\1))",
                  re.sub(r"(\d\.\d+)", r"\1f", glsl))


PLANTS = {
    # the wave phase: theta = w D.xy + 2 pi cycles; a quarter period late
    "phase": ("float theta = water_wave_phase(", "float theta = 1.5707963 + water_wave_phase("),
    # T and B swapped: the grid's +y made orthogonal to N instead of +x
    "tangent": ("vec3(1.0, 0.0, 0.0) - sg_nrm.x * sg_nrm",
                "vec3(0.0, 1.0, 0.0) - sg_nrm.y * sg_nrm"),
}


@pytest.mark.parametrize("plant", sorted(PLANTS))
@pytest.mark.parametrize("target", VERTEX_TARGETS)
def test_a_planted_vertex_error_fails(plant, target):
    require_runner(targets()[target].runner)
    old, new = (_spelled(target, x) for x in PLANTS[plant])
    rep = validate_geometry(T.name, backends=[target], size=(128, 96),
                            sources={target: _planted(target, old, new)})
    bad = {r.output for r in rep.rows if r.stage == "vertex" and not r.ok}
    assert not rep.ok
    assert bad == ({"position", "normal", "tangent"} if plant == "phase" else {"tangent"})
    # GL's own draw of the planted program fails too (the raster check sees the vertices)
    if target != "opencl":
        assert any(r.stage == "raster" and not r.ok for r in rep.rows)


def test_a_frame_output_of_a_geometry_pass_is_a_located_error(tmp_path):
    """The frame does not chain geometry passes yet: saying so at the use, exit 2, instead of
    chaining per-vertex outputs as if they were images."""
    import subprocess
    import sys
    sg = tmp_path / "f.sg"
    sg.write_text("material sea : water {\n  geometry = water_gerstner_mesh()\n}\n\n"
                  "scene f {\n  use sea\n  targets glsl\n  resolution = (64, 64)\n"
                  "  output n = sea.geometry.normal\n}\n")
    r = subprocess.run([sys.executable, "-m", "shadergen", "check", str(sg), "--plan"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 2, r.stderr
    assert f"{sg}:2:3:" in r.stderr and "does not chain geometry passes" in r.stderr
    assert "Traceback" not in r.stderr
