"""Incremental builds (buildcache, incremental, atomic.write_folder): a no-op rebuild touches
no file, a one-material change rewrites only that material's files and the manifest, and
what an incremental build writes is byte for byte what a clean build writes."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from click.testing import CliRunner

from shadergen import atomic
from shadergen.cli import main
from shadergen.synthetic import many_materials
from shadergen.testing import EXAMPLES

SHADERGEN = str(Path(sys.executable).parent / "shadergen")


@pytest.fixture(autouse=True)
def own_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("SHADERGEN_CACHE_DIR", str(tmp_path / "cache"))


def build(*args) -> None:
    r = CliRunner().invoke(main, ["build", *map(str, args), "-q"])
    assert r.exit_code == 0, r.output


def files(folder: Path) -> dict[str, bytes]:
    return {p.relative_to(folder).as_posix(): p.read_bytes()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def stats(folder: Path) -> dict[str, tuple]:
    """Every file's and folder's inode and mtime, the pack folder's own included."""
    out = {".": (folder.stat().st_ino, folder.stat().st_mtime_ns)}
    for p in folder.rglob("*"):
        st = p.stat()
        out[p.relative_to(folder).as_posix()] = (st.st_ino, st.st_mtime_ns)
    return out


def test_a_no_op_rebuild_changes_no_mtime_with_or_without_its_records(tmp_path):
    scene, out = tmp_path / "s.sg", tmp_path / "out"
    scene.write_text(many_materials(5))
    build(scene, "--out", out, "--depfile", out / "many.d")
    before, dep = stats(out / "many"), (out / "many.d").stat().st_mtime_ns
    build(scene, "--out", out, "--depfile", out / "many.d")
    assert stats(out / "many") == before and (out / "many.d").stat().st_mtime_ns == dep
    for record in (tmp_path / "cache").rglob("*.json"):      # no records: bytes compared
        record.unlink()
    build(scene, "--out", out, "--depfile", out / "many.d")
    assert stats(out / "many") == before and (out / "many.d").stat().st_mtime_ns == dep


def test_the_command_lines_own_no_op_path_prints_what_the_build_printed(tmp_path):
    scene, out = tmp_path / "s.sg", tmp_path / "out"
    scene.write_text(many_materials(3))
    env = dict(os.environ, SHADERGEN_CACHE_DIR=str(tmp_path / "cache"))
    run = lambda: subprocess.run([SHADERGEN, "build", str(scene), "--out", str(out)],  # noqa
                                 env=env, capture_output=True, text=True, timeout=120)
    first = run()
    assert first.returncode == 0 and first.stdout.startswith("wrote "), first.stderr
    os.utime(scene, ns=(0, 0))          # an old mtime: the record is not "racy"
    run()
    before = stats(out / "many")
    again = run()
    assert (again.returncode, again.stdout, again.stderr) == (0, first.stdout, "")
    assert stats(out / "many") == before
    (out / "many" / "m0" / "specular.cl").write_text("edited\n")     # the pack changed
    fixed = run()
    assert fixed.returncode == 0 and "edited" not in (out / "many/m0/specular.cl").read_text()


def test_one_changed_material_rewrites_only_its_files_and_the_manifest(tmp_path, monkeypatch):
    scene, out = tmp_path / "s.sg", tmp_path / "out"
    scene.write_text(many_materials(6))
    build(scene, "--out", out)
    before = stats(out / "many")
    scene.write_text(many_materials(6, bump=3))
    build(scene, "--out", out)
    after = stats(out / "many")
    changed = sorted(k for k in after if (out / "many" / k).is_file() and
                     after[k] != before.get(k))    # folders are new: the pack was swapped
    assert changed == ["m3/specular.cl", "m3/specular.es.frag", "m3/specular.frag",
                       "manifest.json"], changed
    clean = tmp_path / "clean"
    monkeypatch.setenv("SHADERGEN_CACHE_DIR", str(tmp_path / "other-cache"))  # from scratch
    build(scene, "--out", clean)
    assert files(clean / "many") == files(out / "many")


def test_unchanged_variants_records_are_spliced_from_the_last_manifest(tmp_path, monkeypatch):
    """The manifest records of unchanged variants are the last build's bytes, not encoded
    again (pack.manifest_text, incremental._record_in); a manifest edited since is not
    trusted, and either way the pack is what a clean build writes."""
    from shadergen import pack
    scene, out = tmp_path / "s.sg", tmp_path / "out"
    scene.write_text(many_materials(6))
    build(scene, "--out", out)
    made, real = [], pack._variant_json
    monkeypatch.setattr(pack, "_variant_json", lambda e: made.append(e.variant.file) or real(e))
    scene.write_text(many_materials(6, bump=3))
    build(scene, "--out", out)
    assert sorted(made) == ["m3/specular.cl", "m3/specular.es.frag", "m3/specular.frag"]
    m = out / "many" / "manifest.json"
    text = m.read_text()
    m.unlink()
    m.write_text(text.replace('"m1"', '"m1" '))      # a new inode, other bytes
    made.clear()
    scene.write_text(many_materials(6, bump=4))
    build(scene, "--out", out)
    assert len(made) == 18                             # nothing spliced from that file
    monkeypatch.setenv("SHADERGEN_CACHE_DIR", str(tmp_path / "other-cache"))
    build(scene, "--out", tmp_path / "clean")
    assert files(tmp_path / "clean" / "many") == files(out / "many")


def test_a_template_edit_rerenders_and_an_edited_pack_file_is_restored(tmp_path):
    scene, out = tmp_path / "s.sg", tmp_path / "out"
    scene.write_text((EXAMPLES / "skin.sg").read_text())
    build(scene, "--out", out)
    want = files(out / "skin")
    f = out / "skin" / "face" / "specular.cl"
    f.write_text(f.read_text() + "// edited\n")
    build(scene, "--out", out)
    assert files(out / "skin") == want


def test_reused_files_are_hard_links_of_the_old_ones(tmp_path):
    dest = tmp_path / "p"
    atomic.write_folder(dest, {"a": b"1", "b": b"2"})
    ino = (dest / "a").stat().st_ino
    atomic.write_folder(dest, {"a": b"1", "b": b"3"})
    assert (dest / "a").stat().st_ino == ino and (dest / "b").read_bytes() == b"3"


def test_j2_output_equals_j1_byte_for_byte(tmp_path, monkeypatch):
    from shadergen import incremental
    scene = tmp_path / "s.sg"
    scene.write_text(many_materials(12))          # 36 variants: past the pool's minimum
    assert 12 * 3 >= incremental._POOL_MIN
    build(scene, "-o", tmp_path / "j1", "-j", "1")
    monkeypatch.setenv("SHADERGEN_CACHE_DIR", str(tmp_path / "cache2"))  # render it all again
    pools = []
    real_pool = incremental.mp.get_context("fork").Pool
    monkeypatch.setattr(incremental.mp, "get_context",
                        lambda m: type("C", (), {"Pool": lambda self, n: pools.append(n) or
                                                 real_pool(n)})())
    build(scene, "-o", tmp_path / "j2", "-j", "2")
    assert pools == [2]                           # the pool did the rendering
    assert files(tmp_path / "j2") == files(tmp_path / "j1")
