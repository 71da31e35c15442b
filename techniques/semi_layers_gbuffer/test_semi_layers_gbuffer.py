"""semi_layers_gbuffer (TECHNIQUES.md s4, slides 33-34): validation of the example on both of
its targets, and the pattern ratios of slide 34, exact in every 2x2 quad."""
from __future__ import annotations

import functools

import numpy as np
import pytest

from shadergen import api
from shadergen.catalog import techniques
from shadergen.target import targets
from shadergen.testing import EXAMPLES, require_runner

EXAMPLE_TARGETS = ("glsl", "opencl")      # examples/semi_transparent.sg's `targets`
# The talk's quality ratios per 2x2 quad (slide 34), in quarters, layer 0 = the solid.
RATIOS = {0: (3, 1), 1: (2, 2), 2: (2, 1, 1), 3: (1, 1, 1, 1)}


@functools.cache
def _report(backend: str):
    return api.validate_file(EXAMPLES / "semi_transparent.sg", backends=[backend])


def _run(technique, inputs, params, backend):
    """Run with `inputs` in declaration order (it is the kernel's argument order)."""
    require_runner(targets()[backend].runner)
    ordered = {n: inputs[n] for n in techniques()[technique].inputs}
    return api.run_technique(technique, ordered, params, backend=backend)


@pytest.mark.parametrize("backend", EXAMPLE_TARGETS)
@pytest.mark.parametrize("technique", ["semi_layers_gbuffer"])
def test_validation_passes(technique, backend):
    require_runner(backend)
    cases = [c for c in _report(backend).cases if c.technique == technique]
    assert cases, f"examples/semi_transparent.sg does not use {technique}"
    for c in cases:
        (b,) = c.backends
        assert b.status == "ok", (c.material, b.status, b.reason,
                                  {k: m.max_abs for k, m in b.metrics.items()})


def _full_coverage(w, h):
    n = np.zeros((h, w, 4), np.float32)
    n[..., 2] = 1.0
    n[..., 3] = 1.0          # covered everywhere
    return {"surface_normal": n, "surface_specular": np.full((h, w, 4), 0.5, np.float32)}


@pytest.mark.parametrize("backend", sorted(targets()))
def test_pattern_ratios_are_exact_in_every_quad(backend):
    w, h = 12, 8
    inputs = _full_coverage(w, h)
    for pattern, ratio in RATIOS.items():
        written = np.zeros((h, w), int)
        counts = []
        for layer in (1, 2, 3):
            out = _run("semi_layers_gbuffer", inputs, {"pattern": pattern, "layer": layer}, backend)
            mine = out["albedo"][..., 0] == 1.0        # killed pixels keep the cleared 0
            written += mine
            counts.append(mine.reshape(h // 2, 2, w // 2, 2).sum(axis=(1, 3)))
        assert written.max() <= 1, f"pattern {pattern}: two layers share a pixel"
        solid = 4 - sum(counts)
        got = [solid] + counts
        want = list(ratio) + [0] * (4 - len(ratio))
        for k in range(4):
            assert (got[k] == want[k]).all(), (pattern, k, got[k])
