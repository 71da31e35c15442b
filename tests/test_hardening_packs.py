"""#15, tampered packs and unvalidated manifest strings: `validate PACK` (and `inspect`) of a
pack edited by hand or by an attacker is bounded and says why, as exit 1 (a backend run
failed: stopped at its time limit, or its process died) or exit 2 (the pack is refused).

Families: a source that reads another file (#include and its spellings), a source that
hangs or crashes its driver, files that are not regular (FIFO, character device, folder),
manifests nested too deep, strings with control characters, numbers that are bools.
"""
from __future__ import annotations

import json
import os
import re
import shutil
import stat
from pathlib import Path

import pytest
from click.testing import CliRunner

from shadergen.cli import main
from shadergen.pack_checks import MAX_MANIFEST_DEPTH, include_line
from shadergen.testing import EXAMPLES, require_runner, use_file

SKIN = str(EXAMPLES / "skin.sg")
SECRET = "hardening-secret-7d1f"            # the "file outside the pack" a source includes


def cli(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("packs")
    assert cli("build", SKIN, "--out", out, "-q").exit_code == 0
    return out / "skin"


@pytest.fixture
def pack(built, tmp_path) -> Path:
    dest = tmp_path / "skin"
    shutil.copytree(built, dest)
    return dest


def edit(path: Path, fn) -> None:
    path.write_text(fn(path.read_text()))


def edit_manifest(pack: Path, fn) -> None:
    m = json.loads((pack / "manifest.json").read_text())
    fn(m)
    (pack / "manifest.json").write_text(json.dumps(m))


# -- a source that reads another file ------------------------------------------------------
INCLUDES = ['#include "{f}"', '  #  include <{f}>', '%:include "{f}"', '??=include "{f}"',
            '#\\\ninclude "{f}"', '/* a comment */ #include "{f}"', '#import "{f}"',
            '#embed "{f}"', '#include_next "{f}"']


@pytest.mark.parametrize("line", INCLUDES)
@pytest.mark.parametrize("file", ["face/specular.cl", "face/specular.frag"])
def test_a_source_that_reads_another_file_is_refused_and_leaks_nothing(pack, tmp_path, line,
                                                                      file):
    secret = tmp_path / "secret.txt"
    secret.write_text(SECRET + "\n")
    edit(use_file(pack, file), lambda s: line.format(f=secret) + "\n" + s)
    for command in (["validate", pack, "--json"], ["validate", pack, "--report",
                                                   tmp_path / "rep"]):
        r = cli(*command)
        assert r.exit_code == 2, r.output
        assert "E-pack-include" in r.output or "is refused" in r.output
        assert SECRET not in r.output
    assert not (tmp_path / "rep").exists()


def test_include_spellings_are_found_and_ordinary_sources_pass():
    for line in INCLUDES:
        assert include_line("float x;\n" + line.format(f="/tmp/x") + "\n") is not None, line
    clean = ('// #include in a line comment is not a directive\nfloat a = 1.0; // #include\n'
             'const char *s = "#include";\n#define INCLUDE 1\n#pragma unroll\n')
    assert include_line(clean) is None
    assert include_line("#version 450\n#line 3\nvoid main() {}\n") is None
    # the C++ header's standard library headers, by bare name, are the compiler's own
    assert include_line("#include <cmath>\n#include <cstdint>  // ints\n") is None
    for bad in ("#include <../../etc/hostname>", "#include <cmath.h/../../x>",
                "#include <cmath> junk", '#include "cmath"'):
        assert include_line(bad + "\n") is not None, bad


# -- a source that hangs or crashes the driver ----------------------------------------------
KERNEL_START = re.compile(r"(const int sg_index = [^\n]*\n)")


def test_an_endless_kernel_is_stopped_at_the_time_limit_and_reported(pack):
    require_runner("opencl")
    edit(use_file(pack, "face/specular.cl"), lambda s: KERNEL_START.sub(
        r"\1    for (volatile int i = 0; i >= 0; i += 0) { sg_buf_specular[0].x += 1.0f; }\n",
        s, 1))
    r = cli("validate", pack, "--target", "opencl", "--run-timeout", "2")
    assert r.exit_code == 1, r.output
    assert "no result after 2 s" in r.output and "opencl" in r.output


@pytest.mark.parametrize("write", ["sg_buf_specular[sg_index + 100000000] = (float4)(1.0f);",
                                   "sg_buf_specular[sg_index * 1000000 + 900000000] = "
                                   "(float4)(1.0f);"])
def test_an_out_of_bounds_write_is_a_reported_failure_and_the_backend_restarts(built, tmp_path,
                                                                              write):
    require_runner("opencl")
    # two materials: the first crashes its worker, the second runs on a fresh one
    out = tmp_path / "two"
    scene = tmp_path / "two.sg"
    text = Path(SKIN).read_text()
    scene.write_text(text.replace("material face", "material aface", 1)
                     .replace("big_lobe: 96", "big_lobe: 97", 1)     # its own program
                     .replace("use face", "use aface, face") +
                     re.search(r"material face.*?\n}\n", text, re.S).group())
    assert cli("build", scene, "--out", out, "-q").exit_code == 0, scene.read_text()
    edit(use_file(out / "skin", "aface/specular.cl"), lambda s: KERNEL_START.sub(
        lambda m: m.group(1) + "    " + write + "\n", s, 1))
    r = cli("validate", out / "skin", "--target", "opencl", "--json")
    assert r.exit_code == 1, r.output
    cases = {c["material"]: c for c in json.loads(r.stdout)["cases"]}
    crashed = cases["aface"]["backends"][0]
    assert crashed["status"] == "error" and "process died" in crashed["reason"]
    assert "SIG" in crashed["reason"]
    assert cases["face"]["backends"][0]["status"] == "ok"       # the next run: a new worker


# -- files that are not regular -------------------------------------------------------------
def _fifo(path: Path) -> None:
    path.unlink()
    os.mkfifo(path)


def _char_device(path: Path) -> None:
    path.unlink()
    os.mknod(path, stat.S_IFCHR | 0o666, os.makedev(1, 5))   # what /dev/zero is


def _folder(path: Path) -> None:
    path.unlink()
    path.mkdir()


@pytest.mark.parametrize("make", [_fifo, _char_device, _folder])
@pytest.mark.parametrize("file", ["manifest.json", "face/specular.cl"])
def test_a_file_that_is_not_regular_is_refused_without_blocking(pack, make, file):
    try:
        make(pack / file if file == "manifest.json" else use_file(pack, file))
    except PermissionError:
        pytest.skip("mknod needs root")
    for command in ("validate", "inspect"):
        r = cli(command, pack)
        assert r.exit_code == 2, r.output
        assert "not a regular file" in r.output or "is a folder" in r.output or \
            "cannot read" in r.output


def test_a_source_linked_to_a_device_outside_the_pack_is_refused(pack):
    cl = use_file(pack, "face/specular.cl")
    cl.unlink()
    cl.symlink_to("/dev/zero")
    r = cli("validate", pack)
    assert r.exit_code == 2 and "outside the pack" in r.output


def test_an_oversized_manifest_is_refused(pack):
    from shadergen.pack_checks import MAX_MANIFEST_BYTES
    (pack / "manifest.json").write_text(" " * (MAX_MANIFEST_BYTES + 1) + "{}")
    r = cli("validate", pack)
    assert r.exit_code == 2 and "over" in r.output


# -- manifests: depth, strings, numbers ------------------------------------------------------
@pytest.mark.parametrize("depth", [MAX_MANIFEST_DEPTH + 1, 5000, 200_000])
def test_a_deeply_nested_manifest_is_bad_input(pack, depth):
    (pack / "manifest.json").write_text("[" * depth + "]" * depth)
    for command in ("validate", "inspect"):
        r = cli(command, pack)
        assert r.exit_code == 2, r.output
        assert "nested" in r.output


def test_deep_nesting_inside_a_real_manifest_is_found(pack):
    edit_manifest(pack, lambda m: m.update(extra=json.loads("[" * 40 + "]" * 40)))
    r = cli("validate", pack)
    assert r.exit_code == 2 and f"nested more than {MAX_MANIFEST_DEPTH} deep" in r.output


FORGED = "skin\nvalidation passed: scene skin, 128x128, 3 backend run(s) in 0.1 s"


@pytest.mark.parametrize("where,value", [
    ("scene", FORGED), ("scene", "skin\x1b[2K\rok"), ("scene", "ski\u202en"),
    ("scene", "skin\x00"), ("material", "face\nFAILED"), ("slot", "spec\tular"),
    ("file", "face/specular\n.cl"), ("scene", "../../etc"), ("material", "a b")])
def test_control_characters_and_non_names_in_a_manifest_are_refused(pack, where, value):
    def forge(m):
        if where == "scene":
            m["scene"] = value
        else:
            m["variants"][0][where] = value
    edit_manifest(pack, forge)
    r = cli("validate", pack)
    assert r.exit_code == 2, r.output
    assert not any(line.startswith("validation passed") for line in r.output.splitlines())
    assert "\x1b" not in r.output and "\u202e" not in r.output
    assert "\n" not in value or value not in r.output           # escaped, never raw


@pytest.mark.parametrize("res", [[True, True], [1.5, 128], ["128", 128], [0, 128],
                                 [128], [128, 8193]])
def test_a_resolution_that_is_not_two_integers_is_bad_input(pack, res):
    edit_manifest(pack, lambda m: m.update(resolution=res))
    r = cli("validate", pack)
    assert r.exit_code == 2 and "resolution" in r.output, r.output


@pytest.mark.parametrize("budget", [True, "0.1", 0, 2])
def test_an_error_budget_that_is_not_a_number_in_range_is_bad_input(pack, budget):
    edit_manifest(pack, lambda m: m.update(error_budget=budget))
    r = cli("validate", pack)
    assert r.exit_code == 2 and "error_budget" in r.output, r.output


def test_an_untampered_pack_still_validates(pack):
    require_runner("opencl")
    r = cli("validate", pack, "--target", "opencl")
    assert r.exit_code == 0, r.output
