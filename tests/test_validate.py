"""`shadergen validate` and validate_pack: table, JSON, skips, exit codes, progress."""
from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from shadergen.testing import EXAMPLES, require_runner, use_file
from shadergen.cli import main
from shadergen.dsl import check_file
from shadergen.pack import build_pack, write_pack
from shadergen.plan import make_plan
from shadergen.reference import REFERENCES
from shadergen.validate import count_cases, validate_pack

SKIN = str(EXAMPLES / "skin.sg")   # one material: small, fast cases
TWO = ("--backend", "glsl", "--backend", "opencl")


def cli(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def _pack():
    return build_pack(make_plan(check_file(SKIN).scene(None)))


@pytest.fixture
def both():
    return require_runner("glsl"), require_runner("opencl")


def test_table_has_every_metric_per_backend_and_pair(both):
    r = cli("validate", SKIN, "--size", "40x24", *TWO)
    assert r.exit_code == 0, r.output
    header = r.stdout.splitlines()[0].split()
    assert header[4:12] == ["max_abs", "max_rel", "rmse", "psnr", "ulp_p99", "nan/inf", "over",
                            "tol"]
    rows = [line.split() for line in r.stdout.splitlines()[1:] if line.startswith("face.")]
    assert {row[2] for row in rows} == {"glsl", "opencl", "glsl~opencl"}
    assert all(row[-1] == "ok" for row in rows)
    assert "40x24" in r.stdout


def test_json_report_carries_the_metrics(both):
    r = cli("validate", SKIN, "--json", "--size", "32x32", "--seed", "3", *TWO)
    assert r.exit_code == 0, r.output
    data = json.loads(r.stdout)
    assert data["ok"] and data["size"] == [32, 32] and data["seed"] == 3 and data["ran"] == 2
    case = data["cases"][0]
    assert case["category"] == "skin" and "pow()" in case["tolerance_reason"]
    m = case["backends"][0]["metrics"]["specular"]
    assert set(m) >= {"max_abs", "max_rel", "rmse", "psnr_db", "ulp", "nan", "inf",
                      "over_tolerance", "tolerance", "ok"}
    assert set(m["ulp"]) == {"p50", "p99", "max"}
    assert case["cross"]["glsl~opencl:specular"]["ok"]


def test_a_device_asked_for_that_cannot_start_is_an_error_with_its_reason(both):
    # an explicit request that cannot be met is an error (#15), not a skipped backend
    for spec in ("opencl=no-such-platform", "opencl=pocl:999"):
        r = cli("validate", SKIN, "--device", spec)
        assert r.exit_code == 3, r.output
        assert f"--device {spec}: " in r.stderr and "E-device" not in r.stdout
    r = cli("validate", SKIN, "--device", "opencl=no-such-platform")
    assert "no OpenCL platform matches --device='no-such-platform'" in r.stderr


def test_only_the_requested_backend_runs(both):
    r = cli("validate", SKIN, "--backend", "opencl", "--json")
    data = json.loads(r.stdout)
    assert [b["target"] for b in data["cases"][0]["backends"]] == ["opencl"]
    assert data["cases"][0]["cross"] == {}


@pytest.mark.parametrize("args,message", [
    (["--backend", "metal"], "has no metal variants"),
    (["--device", "opencl"], "expected TARGET=SPEC"),
    (["--device", "metal=0"], "unknown target 'metal'"),
    (["--size", "12"], "expected WIDTHxHEIGHT"),
])
def test_usage_mistakes_exit_2_without_a_traceback(args, message):
    r = cli("validate", SKIN, *args)
    assert r.exit_code == 2 and message in r.output and "Traceback" not in r.output


def test_progress_when_asked_even_without_a_terminal(both):
    r = cli("validate", SKIN, "--progress", "--size", "16x16")
    assert r.exit_code == 0
    assert "[1/1] face.specular ok" in r.stderr
    assert "[1/1]" not in cli("validate", SKIN, "--size", "16x16").stderr   # not a TTY


def test_a_source_the_backend_rejects_is_an_error_and_exit_1(tmp_path, both):
    dest = write_pack(_pack(), tmp_path / "pack")
    f = use_file(dest, "face/specular.cl")
    f.write_text(f.read_text().replace("float NdotL", "flot NdotL"))
    r = cli("validate", dest)
    assert r.exit_code == 1
    assert "ERROR: compile failed" in r.stdout and "FAILED: face.specular" in r.stderr


def test_a_technique_without_reference_cannot_pass(monkeypatch, both):
    monkeypatch.delitem(REFERENCES, "skin_oily_blinn_phong")
    report = validate_pack(_pack(), (8, 8))
    assert not report.ok and "no float64 reference" in report.failures[0]


def test_validation_is_deterministic_and_every_backend_sees_the_same_inputs(both):
    pack = _pack()
    a, b = validate_pack(pack, (24, 16)), validate_pack(pack, (24, 16))
    assert a.to_json(timings=False) == b.to_json(timings=False)
    assert count_cases(pack) == len(a.cases) == 1
    smap = a.cases[0].inputs["specular_map"]              # declared unorm8: k / 255 exactly
    assert (abs(smap * 255 - (smap * 255).round()) < 1e-4).all()


@pytest.mark.parametrize("broken,message", [
    (lambda inputs, params: 1 / 0, "raised ZeroDivisionError"),
    (lambda inputs, params: {"specular": np.zeros((3, 3, 4))}, "shape (3, 3, 4)"),
    (lambda inputs, params: {}, "output 'specular'"),
])
def test_a_broken_reference_fails_its_case_without_a_traceback(monkeypatch, both, broken,
                                                               message):
    monkeypatch.setitem(REFERENCES, "skin_oily_blinn_phong", broken)
    report = validate_pack(_pack(), (8, 8))
    assert not report.ok and message in report.failures[0]
    r = cli("validate", SKIN, "--size", "8x8")
    assert r.exit_code == 1 and "ERROR: reference of skin_oily_blinn_phong" in r.stdout


def test_every_technique_has_an_independent_reference():
    """Registered, and its module imports nothing that generates code (so a template's logic
    error cannot be copied into the reference)."""
    import ast
    import importlib
    from shadergen.catalog import techniques
    for name in techniques():
        assert name in REFERENCES, f"{name}: no @reference registered"
        module = importlib.import_module(REFERENCES[name].__module__)
        tree = ast.parse(open(module.__file__, encoding="utf-8").read())
        imported = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
        imported |= {n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
        for bad in ("jinja2", "render", "target", "templates", "targets", "shadergen.render"):
            assert not any(m == bad or m.endswith("." + bad) for m in imported), \
                (name, module.__name__, bad)


def test_worker_processes_give_the_serial_figures():
    # validate --jobs: cases in spawned workers (real resolutions); same figures, no images
    pack = _pack()
    serial = validate_pack(pack, (48, 32), jobs=1)
    parallel = validate_pack(pack, (48, 32), jobs=2, keep_images=False)
    assert parallel.to_json(timings=False) == serial.to_json(timings=False)
    assert all(not b.outputs for c in parallel.cases for b in c.backends)


def test_target_is_the_one_spelling_backend_the_old_one():
    # build, validate and tune all say --target; --backend still works for old scripts
    new = cli("validate", SKIN, "--target", "opencl", "--json")
    old = cli("validate", SKIN, "--backend", "opencl", "--json")
    assert new.exit_code == old.exit_code
    if new.exit_code == 0:
        a, b = json.loads(new.output), json.loads(old.output)
        assert [bk["target"] for c in a["cases"] for bk in c["backends"]] == ["opencl"]
        assert [bk["target"] for c in b["cases"] for bk in c["backends"]] == ["opencl"]
    r = cli("validate", SKIN, "--target", "metal")
    assert r.exit_code == 2 and "--target metal" in r.output
