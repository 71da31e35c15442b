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


def _compare_pair_both_ways(a, b, tolerance, channels=4):
    """compare_pair as it was: a full compare each way."""
    from shadergen.metrics import abs_diff, compare
    m = compare(a, b, tolerance, channels)
    back = compare(b, a, tolerance, channels)
    m.nan += back.nan
    m.inf += back.inf
    m.nonfinite += back.nonfinite
    both = np.maximum(abs_diff(a, b, channels), abs_diff(b, a, channels))
    m.over = float(np.mean(both > tolerance)) if both.size else 0.0
    return m


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("channels", [1, 3, 4])
def test_compare_pair_is_the_two_way_compare(seed, channels):
    from shadergen.metrics import compare_pair
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(9, 7, 4)).astype(np.float32)
    b = (a + rng.normal(scale=1e-4, size=a.shape)).astype(np.float32)
    for arr, k in ((a, 5), (b, 7), (a, 3)):     # NaN/Inf on either side, and on both
        flat = arr.reshape(-1)
        flat[rng.choice(flat.size, k, replace=False)] = rng.choice([np.nan, np.inf, -np.inf], k)
    assert compare_pair(a, b, 2e-4, channels) == _compare_pair_both_ways(a, b, 2e-4, channels)


def test_format_float_spells_what_numpy_spells():
    """target.format_float without numpy is numpy's shortest float32 spelling, digit for
    digit, over random bit patterns (denormals and the extremes included) and values."""
    from shadergen.target import format_float

    def numpy_spelling(x):
        s = np.format_float_positional(np.float32(x), unique=True, trim="0")
        if "e" not in s and "." not in s:
            s += ".0"
        return s if not s.endswith(".") else s + "0"
    rng = np.random.default_rng(7)
    bits = rng.integers(0, 2**32, 20000, dtype=np.uint64).astype(np.uint32).view(np.float32)
    values = [float(v) for v in bits if np.isfinite(v)] + \
        list(rng.uniform(-10, 10, 5000)) + \
        list(rng.uniform(0, 1, 5000) * 10.0 ** rng.integers(-12, 12, 5000)) + \
        [0.0, -0.0, 1.0, 0.1, 64.0, 1e-7, 3.4028234e38, 1e-45, 0.028, 16777217.0, 1e40]
    with np.errstate(over="ignore"):                 # 1e40 is inf in float32
        assert [format_float(v) for v in values] == [numpy_spelling(v) for v in values]
