"""`shadergen tune`: error against time for a quality knob, on every target whose runner can
start (by default) or the ones asked for."""
from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from shadergen.cli import main
from shadergen.runners import runnable_targets
from shadergen.target import targets
from shadergen.testing import every_target, not_emitted, runner_for
from shadergen.tune import tune


def _some_runnable_target() -> str:
    if not runnable_targets():
        pytest.skip("no target's runner can start here")
    return runnable_targets()[-1]


def test_fewer_taps_cost_accuracy_and_backends_add_only_their_arithmetic():
    emit = {n for n, t in targets().items() if t.emits("jitter_disk_blur")}
    ran = [n for n in runnable_targets() if n in emit]
    if not ran:
        pytest.skip("no target's runner can start here")
    r = tune("jitter_disk_blur", values=[4, 24], truth=32, size=(48, 32), repeat=1)
    # by default: every target (that emits it) whose runner starts; the others are skipped
    # with the reason
    assert set(r.skipped) == emit - set(ran)
    few, many = r.points
    assert few.algorithmic.rmse > 2 * many.algorithmic.rmse > 0
    for p in r.points:
        assert set(p.seconds) == set(ran)
        for name in ran:
            assert p.seconds[name] > 0
            # the backend's output differs from the truth by the algorithm's error, plus no
            # more than the technique's tolerance of arithmetic
            assert abs(p.error[name].max_abs - p.algorithmic.max_abs) <= 1e-4


@pytest.mark.parametrize("target", every_target())
def test_at_the_truth_setting_nothing_is_given_up(target):
    if not_emitted("jitter_disk_blur", target):
        pytest.skip(not_emitted("jitter_disk_blur", target))
    runner_for(target)
    r = tune("jitter_disk_blur", values=[32], truth=32, size=(32, 32), backends=[target],
             repeat=1)
    assert r.points[0].algorithmic.max_abs == 0.0
    assert r.points[0].error[target].max_abs < 1e-4
    assert set(r.points[0].seconds) == {target}


def test_cli_prints_a_table_and_json():
    name = _some_runnable_target()
    args = ["tune", "jitter_alt_blur", "--size", "32x32", "--repeat", "1", "--backend", name]
    out = CliRunner().invoke(main, args)
    assert out.exit_code == 0, out.output
    assert f"{name} ms" in out.output and "algorithmic rmse" in out.output
    data = json.loads(CliRunner().invoke(main, args + ["--json"]).output)
    assert data["knob"] == "taps" and [p["value"] for p in data["points"]] == [2, 4, 8]


def test_bad_requests_are_diagnostics_with_exit_2():
    for args, words in ((["skin_oily_blinn_phong"], "no quality knob"),
                        (["jitter_disk_blur", "--values", "2,4"], "outside its range [4, 32]"),
                        (["jitter_alt_blur", "--values", "2.5"], "taps = 2.5 is not an int"),
                        (["jitter_alt_blur", "--truth", "inf"], "taps = inf is not an int"),
                        (["jitter_disk_blur", "--values", "a,b"], "comma-separated numbers"),
                        (["jitter_disk_blur", "--knob", "nope"], "no parameter 'nope'"),
                        (["no_such_technique"], "unknown technique")):
        r = CliRunner().invoke(main, ["tune", *args])
        assert r.exit_code == 2 and words in r.output, (args, r.output)
