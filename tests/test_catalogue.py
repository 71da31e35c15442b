"""Every technique of the catalogue, on every backend that runs here, against its reference."""
from __future__ import annotations

import pytest

from shadergen.testing import require_runner
from shadergen import api
from shadergen.catalog import techniques
from shadergen.target import targets

SIZE = (96, 64)            # not square: a swapped x/y shows up


@pytest.mark.parametrize("target", sorted(targets()))
@pytest.mark.parametrize("technique", sorted(techniques()))
def test_validates_against_the_float64_reference(technique, target):
    require_runner(targets()[target].runner)
    case = api.validate_technique(technique, backends=[target], size=SIZE)
    (b,) = case.backends
    assert b.status == "ok", (b.status, b.reason, {k: m.max_abs for k, m in b.metrics.items()})
