"""examples/host/draw_geometry.py, the host that draws a pack's geometry passes knowing only
the pack (docs/geometry.md): run with shadergen unimportable, what it draws is the float64
reference's raster of the same mesh and view away from silhouettes (the validation's own
rule); a planted pipeline-state change in the manifest (cull front faces) shows."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from shadergen import geometry
from shadergen.catalog import techniques
from shadergen.geometry_pack import MESH_GRID, VIEW_SIZE
from shadergen.geometry_validate import raster_rows, shade_reference
from shadergen.reference import REFERENCES
from shadergen.runners import BackendUnavailable, get_runner

ROOT = Path(__file__).resolve().parents[1]
HOST = ROOT / "examples" / "host" / "draw_geometry.py"
T = techniques()["water_gerstner_mesh"]


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    try:
        runner = get_runner("glsl")
    except BackendUnavailable as e:
        pytest.skip(f"glsl: {e}")
    root = tmp_path_factory.mktemp("geomhost")
    subprocess.run([sys.executable, "-m", "shadergen", "build", str(ROOT / "examples" /
                    "water.sg"), "-o", str(root / "pack"), "--material", "ocean_mesh", "-q"],
                   check=True, cwd=ROOT)
    block = root / "block" / "shadergen"
    block.mkdir(parents=True)
    (block / "__init__.py").write_text("raise ImportError('the host must not import shadergen')\n")
    return {"root": root, "pack": root / "pack", "bits": runner.subpixel_bits(),
            "env": {**os.environ, "PYTHONPATH": str(root / "block")}}


def _host(work, pack, out, target):
    return subprocess.run([sys.executable, str(HOST), str(pack), "--out", str(out),
                           "--target", target], cwd=work["root"], env=work["env"],
                          capture_output=True, text=True, timeout=600)


def _reference(params):
    """The reference's pixels of the pass at the pack's mesh and validation view."""
    m = json.loads((Path(params["pack"]) / "manifest.json").read_text())
    v = next(v for v in m["variants"] if v["target"] == "glsl" and "geometry" in v)
    values = {k: p["value"] for k, p in v["params"].items()}
    grid = np.frombuffer((Path(params["pack"]) / v["geometry"]["mesh"]["file"]).read_bytes(),
                         "<f4").reshape(MESH_GRID[1], MESH_GRID[0], 4)
    ref = REFERENCES[T.name]({"grid": grid.astype(np.float64)}, values)
    tris = geometry.grid_mesh(*MESH_GRID)
    mvp = np.asarray(v["geometry"]["camera"]["validation_view"]["model_view_proj"])
    vis = geometry.rasterize(geometry.clip_positions(ref["position"], mvp), tris, VIEW_SIZE)
    pixels = shade_reference(T.name, {o: geometry.interpolate(vis, ref[o]) for o in T.outputs},
                             values)
    return vis, tris, pixels


@pytest.mark.parametrize("target", ["glsl", "glsl_es"])
def test_the_host_draws_what_the_reference_rasterizes(work, target):
    out = work["root"] / f"out-{target}"
    r = _host(work, work["pack"], out, target)
    assert r.returncode == 0, r.stderr
    drawn = dict(np.load(out / f"ocean_mesh.geometry.{target}.npz"))
    vis, tris, pixels = _reference({"pack": work["pack"]})
    sil = geometry.silhouette(vis, tris)
    rows = raster_rows(target, drawn, pixels, vis, tris, sil, T.tolerance.max_abs, work["bits"],
                       list(T.geometry["targets"]))
    assert all(row.ok for row in rows), [(row.output, row.max_abs, row.note) for row in rows]
    assert (sil & vis.covered).sum() <= 0.02 * vis.covered.sum()
    assert (out / f"ocean_mesh.geometry.{target}.png").stat().st_size > 1000


def test_the_host_follows_the_manifests_pipeline_state(work, tmp_path):
    """Planted: the manifest says cull front faces; the host culls, and its picture parts
    from the reference's (which draws both faces, as the declared pass does)."""
    import shutil
    pack = tmp_path / "pack"
    shutil.copytree(work["pack"], pack)
    mpath = pack / "manifest.json"
    m = json.loads(mpath.read_text())
    for v in m["variants"]:
        if "geometry" in v and "pipeline" in v["geometry"]:
            v["geometry"]["pipeline"]["cull"] = "front"
    mpath.write_text(json.dumps(m))
    r = _host(work, pack, tmp_path / "out", "glsl")
    assert r.returncode == 0, r.stderr
    drawn = dict(np.load(tmp_path / "out" / "ocean_mesh.geometry.glsl.npz"))
    vis, tris, pixels = _reference({"pack": work["pack"]})
    rows = raster_rows("glsl", drawn, pixels, vis, tris, geometry.silhouette(vis, tris),
                       T.tolerance.max_abs, work["bits"], list(T.geometry["targets"]))
    assert not all(row.ok for row in rows)


def test_a_missing_mesh_file_is_a_pack_error(work, tmp_path):
    import shutil
    pack = tmp_path / "pack"
    shutil.copytree(work["pack"], pack)
    (pack / "ocean_mesh" / "geometry.mesh.f32").unlink()
    r = _host(work, pack, tmp_path / "out", "glsl")
    assert r.returncode == 2 and "geometry.mesh.f32" in r.stderr


def test_validation_draws_the_shipped_fragment_program(work, tmp_path):
    """`shadergen validate PACK` draws GL's raster with the fragment program as the pack
    holds it: an edit there (the tangent's handedness) fails the raster check."""
    import shutil
    from shadergen.geometry_validate import validate_pack_geometry
    from shadergen.pack import load_pack
    pack = tmp_path / "pack"
    shutil.copytree(work["pack"], pack)
    (rep,) = validate_pack_geometry(load_pack(pack), only=["glsl"])
    assert rep.ok, rep.table()
    frag = pack / "ocean_mesh" / "geometry.frag"
    text = frag.read_text()
    old = "sg_out_tangent = vec4(sg_t, sg_in_tangent.w);"
    assert old in text
    frag.write_text(text.replace(old, "sg_out_tangent = vec4(sg_t, -sg_in_tangent.w);"))
    (rep,) = validate_pack_geometry(load_pack(pack), only=["glsl"])
    bad = {(r.stage, r.output) for r in rep.rows if not r.ok}
    assert bad == {("raster", "tangent")}
