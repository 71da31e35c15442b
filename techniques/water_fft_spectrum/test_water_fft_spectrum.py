"""water_fft_spectrum (seed slide 84): the time evolution's phase w t stays exact at the end of
the declared time range (formed in double-float and reduced modulo 2 pi before cos/sin; a
float32 w t erred 1.3x the tolerance there). Validation on every target is
tests/test_catalogue.py's."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen import api
from shadergen.catalog import techniques
from shadergen.target import targets
from shadergen.testing import require_runner

TARGETS = sorted(targets())
DEFAULTS = {n: p.default for n, p in techniques()["water_fft_spectrum"].params.items()}
TOL = techniques()["water_fft_spectrum"].tolerance.max_abs


@pytest.mark.parametrize("backend", TARGETS)
def test_the_phase_is_exact_at_the_end_of_the_time_range(backend):
    """t = 600 s (w t up to 5.6e3 rad): within a tenth of the tolerance of the float64
    reference (1.3x the tolerance before the reduction)."""
    require_runner(targets()[backend].runner)
    inp = api.default_inputs("water_fft_spectrum", (64, 64))
    params = DEFAULTS | {"time": 600.0}
    ref = api.run_reference("water_fft_spectrum", inp, params)["spectrum"]
    got = api.run_technique("water_fft_spectrum", inp, params, backend)["spectrum"]
    assert (np.abs(got - ref) / np.maximum(1.0, np.abs(ref))).max() < 0.1 * TOL
