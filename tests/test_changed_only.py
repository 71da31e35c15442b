"""validate --changed-only: a case unchanged since a passing run is skipped and counted; an
edited source, another seed or a failing case runs again."""
from __future__ import annotations

from pathlib import Path

import pytest
from click.testing import CliRunner

from shadergen.cli import main
from shadergen.testing import EXAMPLES, require_runner, use_file

SKIN = str(EXAMPLES / "skin.sg")


@pytest.fixture(autouse=True)
def own_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("SHADERGEN_CACHE_DIR", str(tmp_path / "cache"))


def validate(*args):
    return CliRunner().invoke(main, ["validate", *map(str, args), "--target", "opencl",
                                     "--size", "16x16", "--changed-only"])


def test_an_unchanged_passing_case_is_skipped_and_said(tmp_path):
    require_runner("opencl")
    first = validate(SKIN)
    assert first.exit_code == 0 and "unchanged" not in first.output, first.output
    again = validate(SKIN)
    assert again.exit_code == 0, again.output
    assert "1 case(s) unchanged since a passing run" in again.output
    assert "nothing changed since the last passing run" in again.output
    other_seed = CliRunner().invoke(main, ["validate", SKIN, "--target", "opencl", "--size",
                                           "16x16", "--changed-only", "--seed", "3"])
    assert other_seed.exit_code == 0 and "unchanged" not in other_seed.output


def test_an_edited_source_runs_again_and_a_failure_is_not_remembered(tmp_path):
    require_runner("opencl")
    assert CliRunner().invoke(main, ["build", SKIN, "--out", tmp_path, "-q"]).exit_code == 0
    pack = tmp_path / "skin"
    assert validate(pack).exit_code == 0
    cl = use_file(pack, "face/specular.cl")
    cl.write_text(cl.read_text().replace("0.028f", "0.05f"))
    for _ in range(2):                              # failing: run (and fail) every time
        r = validate(pack)
        assert r.exit_code == 1 and "unchanged" not in r.output, r.output
    cl.write_text(cl.read_text().replace("0.05f", "0.028f"))
    assert "1 case(s) unchanged" in validate(pack).output    # the passing bytes again
