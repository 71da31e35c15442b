"""The builtin parity suite: every dialect builtin on every backend, within its specification's
bound or explained; the suite catches a wrong mapping; docs/precision.md carries the table."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from shadergen.testing import ROOT, require_runner
from shadergen import parity
from shadergen.target import targets


@pytest.fixture(scope="module")
def suite():
    for name in ("glsl", "opencl"):
        require_runner(targets()[name].runner)
    return parity.run_suite()


def test_every_builtin_is_within_its_bound_or_explained(suite):
    rows, devices = suite
    assert {r.builtin.name for r in rows} == {b.name for b in parity.BUILTINS}
    assert parity.violations(rows) == []
    for r in rows:
        assert r.n >= 50, f"{r.builtin.name}: only {r.n} inputs scored"
        for t in ("glsl", "opencl"):
            assert t in r.max_ulp, f"{r.builtin.name} did not run on {t}"


def test_glsl_es_matches_desktop_glsl_on_the_same_driver(suite):
    rows, devices = suite
    if "glsl_es" not in rows[0].max_ulp:
        pytest.skip(f"glsl_es: {devices.get('glsl_es')}")
    for r in rows:
        assert r.max_ulp["glsl_es"] == r.max_ulp["glsl"], r.builtin.name


def test_the_grid_holds_the_edge_values():
    seen = np.concatenate([b.make_inputs()[0].ravel() for b in parity.BUILTINS
                           if b.shape != "v"])
    assert (seen == 0).any() and np.signbit(seen[seen == 0]).any()       # +0 and -0
    assert ((np.abs(seen) > 0) & (np.abs(seen) < parity.FLT_MIN)).any()   # denormals
    assert np.isposinf(seen).any() and np.isneginf(seen).any()
    assert (seen == 1).any() and (np.abs(seen) >= 1e30).any()
    for b in parity.BUILTINS:                 # inf where the result is defined for it
        a = b.make_inputs()[0]
        if b.shape != "v" and b.keep is None:
            assert np.isinf(a).any(), b.name


def test_exact_rows_really_are_exact(suite):
    rows, _ = suite
    for r in rows:
        if r.builtin.glsl is parity.EXACT:
            assert all(v == 0 for v in r.max_ulp.values()), (r.builtin.name, r.max_ulp)


@pytest.mark.parametrize("rename,builtin", [({"mod": "fmod"}, "mod"),          # truncated
                                            ({"atan2": "atan2pi"}, "atan2"),   # in half-turns
                                            ({"inversesqrt": "sqrt"}, "inversesqrt")])
def test_the_suite_catches_a_wrong_mapping(rename, builtin):
    require_runner("opencl")
    cl = targets()["opencl"]
    planted = dataclasses.replace(cl, rename={**cl.rename, **rename})
    rows, _ = parity.run_suite(["opencl"], [builtin], override={"opencl": planted})
    bad = parity.violations(rows)
    assert len(bad) == 1 and bad[0].startswith(f"{builtin} on opencl"), bad


def test_score_counts_flushed_denormals_and_overflow_as_exact():
    b = parity.BY_NAME["exp"]
    a = np.array([200.0, 0.0, -200.0, 1.0])
    r = np.float32([np.inf, 1.0, 0.0, math.e])                 # exp(200) overflows float32
    err, defined, flushed, _ = parity.score(b, a, a * 0, a * 0, r)
    assert defined.all() and err.tolist() == [0.0, 0.0, 0.0, 0.0]
    r_bad = np.float32([1e38, 1.0, 0.0, 2.7])
    err, *_ = parity.score(b, a, a * 0, a * 0, r_bad)
    assert err[0] > 1e50 and err[3] > 1e4          # 2.7 for e: 76679 ULP


def test_precision_doc_holds_the_table_and_the_command():
    doc = (ROOT / "docs" / "precision.md").read_text(encoding="utf-8")
    assert "shadergen precision --out docs/precision.md" in doc
    assert parity.BEGIN in doc and parity.END in doc
    block = doc.split(parity.BEGIN, 1)[1].split(parity.END, 1)[0]
    for b in parity.BUILTINS:
        assert f"| `{b.call}` |" in block, f"docs/precision.md lacks {b.name}: rerun the command"
    assert "VIOLATION" not in block


def test_precision_command_replaces_only_the_generated_block(tmp_path):
    from click.testing import CliRunner
    from shadergen.cli import main
    require_runner("opencl")
    doc = tmp_path / "p.md"
    doc.write_text(f"# Title\nhand text\n{parity.BEGIN}\nold table\n{parity.END}\ntail\n")
    r = CliRunner().invoke(main, ["precision", "--out", str(doc), "--target", "opencl"])
    assert r.exit_code == 0, r.output
    text = doc.read_text()
    assert text.startswith("# Title\nhand text\n") and text.endswith(f"{parity.END}\ntail\n")
    assert "old table" not in text and "| `abs(a)` |" in text and "opencl max ULP" in text


def test_precision_command_rejects_an_unknown_target():
    from click.testing import CliRunner
    from shadergen.cli import main
    r = CliRunner().invoke(main, ["precision", "--target", "metal"])
    assert r.exit_code == 2 and "unknown target" in r.output


def test_an_explanation_covers_only_the_form_it_names():
    row = parity.Row(parity.BY_NAME["sin"], n=1, max_ulp={"opencl": 1e9}, over={"opencl": 2},
                     worst={"opencl": (0.0, 0.0, 0.0, 1.0, 0.0)},
                     over_by_form={"opencl": {"vec4": 1, "scalar": 0}})
    assert parity.status(row, "opencl") == "explained"
    row.over_by_form["opencl"]["scalar"] = 1          # PoCL's note is about vec4 calls only
    assert parity.status(row, "opencl") == "VIOLATION"
    assert parity.violations([row])[0].startswith("sin on opencl")
