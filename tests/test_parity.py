"""The builtin parity suite: every dialect builtin on every backend, within its specification's
bound or explained; docs/precision.md carries the table. The bounds are declared by the
target folders (targets/<t>/precision.py), keyed by specification; a target's own checks
(its mappings caught by the suite, its runtime's recorded deviations) are in its folder."""
from __future__ import annotations

import math

import numpy as np
import pytest

from shadergen.testing import ROOT, every_target
from shadergen import parity
from shadergen.runners import runnable_targets
from shadergen.target import targets


@pytest.fixture(scope="module")
def suite():
    if not runnable_targets():
        pytest.skip("no target's runner can start here")
    return parity.run_suite()


def test_every_builtin_is_within_its_bound_or_explained(suite):
    rows, devices = suite
    assert {r.builtin.name for r in rows} == {b.name for b in parity.BUILTINS}
    assert parity.violations(rows) == []
    for r in rows:
        assert r.n >= 50, f"{r.builtin.name}: only {r.n} inputs scored"
        for t in runnable_targets():
            assert t in r.max_ulp, f"{r.builtin.name} did not run on {t}"


def test_every_specification_bounds_every_builtin():
    assert parity.specs(), "no targets/*/precision.py declares a specification"
    for name, spec in parity.specs().items():
        assert spec.name == name and spec.title
        assert set(spec.bounds) == set(parity.BY_NAME), name
        assert all(isinstance(b, parity.Bound) for b in spec.bounds.values()), name
    for b in parity.BUILTINS:
        assert set(b.bounds) == set(parity.specs()), b.name


@pytest.mark.parametrize("target", every_target())
def test_every_target_is_bound_by_a_declared_specification(target):
    t = targets()[target]
    spec = parity.spec_of(t)
    assert spec.name == t.options["precision_spec"]
    for b in parity.BUILTINS:
        assert parity._bound_for(b, t) is b.bounds[spec.name] is spec.bounds[b.name]
    for (builtin, form), why in parity.deviations(t).items():
        assert builtin in parity.BY_NAME and form in ("vec4", "scalar", "vec3") and why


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
    exact = [r for r in rows if all(bd is parity.EXACT for bd in r.builtin.bounds.values())]
    assert len(exact) >= 10
    for r in exact:
        assert all(v == 0 for v in r.max_ulp.values()), (r.builtin.name, r.max_ulp)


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
    for spec in parity.specs().values():
        assert f"| {spec.title} bound |" in block
    assert "VIOLATION" not in block


def test_precision_command_replaces_only_the_generated_block(tmp_path):
    from click.testing import CliRunner
    from shadergen.cli import main
    if not runnable_targets():
        pytest.skip("no target's runner can start here")
    name = runnable_targets()[-1]
    doc = tmp_path / "p.md"
    doc.write_text(f"# Title\nhand text\n{parity.BEGIN}\nold table\n{parity.END}\ntail\n")
    r = CliRunner().invoke(main, ["precision", "--out", str(doc), "--target", name])
    assert r.exit_code == 0, r.output
    text = doc.read_text()
    assert text.startswith("# Title\nhand text\n") and text.endswith(f"{parity.END}\ntail\n")
    assert "old table" not in text and "| `abs(a)` |" in text and f"{name} max ULP" in text


def test_precision_command_rejects_an_unknown_target():
    from click.testing import CliRunner
    from shadergen.cli import main
    r = CliRunner().invoke(main, ["precision", "--target", "metal"])
    assert r.exit_code == 2 and "unknown target" in r.output
