"""#15: exit 70 where the input is at fault, FIFOs as FILE, explicit devices, data loss.

Each is bad input or a stated resource error (exit 2; exit 3 for a device asked for that is
not there), never a traceback: device indexes in digits that are not ASCII (from --device
and the environment), a full disk under build / fmt / --depfile / --report (a real, tiny
tmpfs, and a file-size limit), a memory limit under a large --size; a FIFO given where a
file is read; a build never deletes what is not a pack, through a symbolic link either.
"""
from __future__ import annotations

import contextlib
import os
import resource
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from shadergen.cli import main
from shadergen.testing import EXAMPLES, ROOT, require_runner, use_file

SKIN = str(EXAMPLES / "skin.sg")


def cli(*args, env=None):
    return CliRunner().invoke(main, [str(a) for a in args], env=env)


def proc(*args, limits=(), timeout=300):
    """The real CLI in a subprocess under resource limits ((resource, value) pairs)."""
    def apply():
        for res, value in limits:
            resource.setrlimit(res, (value, value))
    return subprocess.run([sys.executable, "-m", "shadergen", *map(str, args)],
                          capture_output=True, text=True, cwd=ROOT, timeout=timeout,
                          preexec_fn=apply)


def no_traceback(r) -> bool:
    out = r.output if hasattr(r, "output") else r.stdout + r.stderr
    return "Traceback" not in out and "internal error" not in out


# -- device indexes -------------------------------------------------------------------------
@pytest.mark.parametrize("spec", ["opencl=pocl:²", "opencl=pocl:¹²", "glsl=egl:٣",
                                  "opencl=:٠", "opencl=pocl:-1", "glsl=egl:1.0"])
def test_a_device_index_that_is_not_ascii_digits_is_bad_input(spec):
    r = cli("validate", SKIN, "--device", spec)
    assert r.exit_code == 2 and no_traceback(r), r.output
    assert "expected NAME[:INDEX]" in r.output


@pytest.mark.parametrize("variable", ["SHADERGEN_CL_DEVICE", "SHADERGEN_GL_DEVICE"])
@pytest.mark.parametrize("value", ["²", "٣", "-1", "0x1", "1 "])
def test_a_device_variable_that_is_not_an_index_is_bad_input(variable, value):
    r = cli("validate", SKIN, env={variable: value})
    assert r.exit_code == 2 and no_traceback(r), r.output
    assert f"{variable}={value!r} is not a device index" in r.output


@pytest.mark.parametrize("spec", ["opencl=pocl:999", "opencl=no-such-platform"])
def test_a_device_asked_for_that_is_not_there_is_an_error(spec):
    require_runner("opencl")
    r = cli("validate", SKIN, "--device", spec)
    assert r.exit_code == 3 and no_traceback(r), r.output
    assert "validation passed" not in r.output and f"--device {spec}" in r.output


# -- a full disk ----------------------------------------------------------------------------
@pytest.fixture
def small_disk(tmp_path):
    """A 64 KiB tmpfs (root only: skipped elsewhere); fill(n) leaves n bytes free."""
    mnt = tmp_path / "disk"
    mnt.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(mnt)],
                       capture_output=True)
    if r.returncode != 0:
        pytest.skip("cannot mount a tmpfs here (needs root)")

    def fill(free: int = 0) -> None:
        with open(mnt / ".filler", "ab") as f, contextlib.suppress(OSError):
            while shutil.disk_usage(mnt).free > free:
                f.write(b"\0" * 1024)
                f.flush()
    try:
        yield mnt, fill
    finally:
        subprocess.run(["umount", "-l", str(mnt)], capture_output=True)


def _files(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file() and p.name != ".filler"}


def test_a_full_disk_under_build_is_exit_2_and_the_old_pack_stays(small_disk):
    mnt, fill = small_disk
    assert cli("build", SKIN, "--out", mnt, "--target", "glsl", "-q").exit_code == 0
    before = _files(mnt)
    fill()
    r = cli("build", SKIN, "--out", mnt, "-q")             # another pack: all targets
    assert r.exit_code == 2 and no_traceback(r), r.output
    assert "No space left on device" in r.output
    assert _files(mnt) == before                            # the old pack whole, no temp


def test_a_full_disk_under_fmt_is_exit_2_and_the_file_stays(small_disk):
    mnt, fill = small_disk
    f = mnt / "skin.sg"
    f.write_text(Path(SKIN).read_text().replace("scene skin {", "scene   skin {"))
    before = f.read_bytes()
    fill()
    r = cli("fmt", f)
    assert r.exit_code == 2 and no_traceback(r) and "No space left" in r.output, r.output
    assert f.read_bytes() == before


def test_a_full_disk_under_depfile_and_report_is_exit_2(small_disk, tmp_path):
    require_runner("opencl")
    mnt, fill = small_disk
    fill()
    r = cli("build", SKIN, "--out", tmp_path / "out", "--depfile", mnt / "skin.d", "-q")
    assert r.exit_code == 2 and no_traceback(r) and "No space left" in r.output, r.output
    assert not (mnt / "skin.d").exists()
    r = cli("validate", SKIN, "--target", "opencl", "--size", "16x16", "--report", mnt / "rep")
    assert r.exit_code == 2 and no_traceback(r) and "No space left" in r.output, r.output


def test_a_file_size_limit_under_build_is_exit_2():
    # RLIMIT_FSIZE: writes past it fail with EFBIG (Python ignores SIGXFSZ)
    out = Path(os.environ.get("TMPDIR", "/tmp")) / f"sg-fsize-{os.getpid()}"
    try:
        r = proc("build", SKIN, "--out", out, limits=[(resource.RLIMIT_FSIZE, 512)])
        assert r.returncode == 2 and no_traceback(r), r.stderr
        assert "File too large" in r.stderr
        assert not (out / "skin").exists()
    finally:
        shutil.rmtree(out, ignore_errors=True)


@pytest.mark.slow
def test_a_large_size_under_a_memory_limit_is_exit_2():
    r = proc("validate", SKIN, "--size", "8192x8192",
             limits=[(resource.RLIMIT_AS, 3 << 30)], timeout=600)
    assert r.returncode == 2 and no_traceback(r), r.stderr[-2000:]
    assert "out of memory" in r.stderr


# -- a FIFO where a file is read -------------------------------------------------------------
@pytest.mark.parametrize("command", [["check"], ["fmt"], ["fmt", "--check"], ["build"],
                                     ["validate"]])
def test_a_fifo_as_file_is_refused_without_blocking(tmp_path, command):
    fifo = tmp_path / "scene.sg"
    os.mkfifo(fifo)
    r = proc(*command, fifo, timeout=60)      # a blocking read would hit the timeout
    assert r.returncode == 2 and no_traceback(r), r.stderr
    assert "is a FIFO, not a regular file" in r.stderr


def test_a_fifo_or_device_as_depfile_is_refused_and_left_alone(tmp_path):
    fifo = tmp_path / "dep.d"
    os.mkfifo(fifo)
    r = cli("build", SKIN, "--out", tmp_path / "out", "--depfile", fifo)
    assert r.exit_code == 2 and "not a regular file" in r.output
    assert fifo.exists() and not fifo.is_file()
    assert not (tmp_path / "out/skin").exists()         # refused before anything is written


# -- a build never deletes what is not a pack -----------------------------------------------
def test_a_build_replaces_no_user_folder_directly_or_through_a_link(tmp_path):
    user = tmp_path / "user"
    user.mkdir()
    (user / "notes.txt").write_text("precious")
    out = tmp_path / "out"
    out.mkdir()
    (out / "skin").symlink_to(user)                      # out/<scene> links to user files
    r = cli("build", SKIN, "--out", out)
    assert r.exit_code == 2 and "E-not-a-pack" not in r.stdout and "not a shadergen pack" \
        in r.output
    assert (user / "notes.txt").read_text() == "precious"
    here = tmp_path / "skin"                             # --out . where a folder 'skin' is
    here.mkdir()
    (here / "a.txt").write_text("mine")
    r = cli("build", SKIN, "--out", tmp_path)
    assert r.exit_code == 2 and (here / "a.txt").read_text() == "mine"
    r = cli("build", SKIN, "-o", user)
    assert r.exit_code == 2 and (user / "notes.txt").read_text() == "precious"


def test_a_users_file_put_in_a_pack_folder_is_not_deleted_by_a_rebuild(tmp_path):
    assert cli("build", SKIN, "--out", tmp_path, "-q").exit_code == 0
    notes = use_file(tmp_path / "skin", "face/specular.frag").parent / "notes.txt"
    notes.write_text("mine")
    r = cli("build", SKIN, "--out", tmp_path, "--target", "glsl")
    assert r.exit_code == 2 and "notes.txt" in r.output, r.output
    assert notes.read_text() == "mine"
    notes.unlink()
    r = cli("build", SKIN, "--out", tmp_path, "--depfile", tmp_path / "skin/skin.d", "-q")
    assert r.exit_code == 0, r.output                    # its own depfile is the pack's
    assert cli("build", SKIN, "--out", tmp_path, "--depfile", tmp_path / "skin/skin.d",
               "--target", "glsl", "-q").exit_code == 0


def test_a_link_to_a_pack_replaces_the_pack_and_keeps_the_link(tmp_path):
    assert cli("build", SKIN, "--out", tmp_path / "packs", "-q").exit_code == 0
    out = tmp_path / "out"
    out.mkdir()
    (out / "skin").symlink_to(tmp_path / "packs/skin")
    r = cli("build", SKIN, "--out", out, "--target", "glsl", "-q")
    assert r.exit_code == 0, r.output
    assert (out / "skin").is_symlink()
    frag = use_file(tmp_path / "packs/skin", "face/specular.frag")
    assert sorted(p.name for p in frag.parent.iterdir()) == [frag.name]


@pytest.mark.parametrize("size", ["٣x٣", "１６x１６", "16x16x16", "0x16", "8193x1"])
def test_a_size_that_is_not_two_ascii_numbers_in_range_is_bad_input(size):
    r = cli("validate", SKIN, "--size", size)
    assert r.exit_code == 2 and "expected WIDTHxHEIGHT" in r.output, r.output
