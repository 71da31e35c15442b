"""Faster forms of slow code compute exactly what the plain forms did."""
from __future__ import annotations

import json

import numpy as np
import pytest

from shadergen import jsonfmt
from shadergen.tables import jitter


def test_the_fast_manifest_encoder_is_json_dumps_indent_2():
    samples = [{}, [], {"b": [1, 2.5, -0.0, 1e-7, 1e300, True, False, None, "\u00e9\n\"",
                              [], {}]},
               {"a": {"z": [{"y": 3}], "x": float("nan")}}, [float("inf"), -1, "x", 10**30]]
    for s in samples:
        assert jsonfmt.dumps(s) == json.dumps(s, indent=2, sort_keys=True)


@pytest.mark.parametrize("n", [1, 2, 3, 8, 9, 12, 16, 24, 32, 48, 64])
def test_poisson_tables_are_those_of_the_one_dart_at_a_time_loop(n):
    fast, d = jitter._poisson.__wrapped__(n)
    slow, d_slow = jitter._poisson_one_dart_at_a_time(n)
    assert np.array_equal(fast, slow) and d == d_slow
