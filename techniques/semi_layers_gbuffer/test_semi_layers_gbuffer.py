"""semi_layers_gbuffer (TECHNIQUES.md s4, slides 33-34): validation of the example on both of
its targets, and the pattern ratios of slide 34, exact in every 2x2 quad."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen.target import targets
from shadergen.techniques._testing.semi_sheets import full_coverage
from shadergen.testing import assert_example_validates, run_on

EXAMPLE_TARGETS = ("glsl", "opencl", "vulkan")      # examples/semi_transparent.sg's `targets`
# The talk's quality ratios per 2x2 quad (slide 34), in quarters, layer 0 = the solid.
RATIOS = {0: (3, 1), 1: (2, 2), 2: (2, 1, 1), 3: (1, 1, 1, 1)}


@pytest.mark.parametrize("backend", EXAMPLE_TARGETS)
@pytest.mark.parametrize("technique", ["semi_layers_gbuffer"])
def test_validation_passes(technique, backend):
    assert_example_validates("semi_transparent.sg", technique, backend)


@pytest.mark.parametrize("backend", sorted(targets()))
def test_pattern_ratios_are_exact_in_every_quad(backend):
    w, h = 12, 8
    inputs = full_coverage(w, h)
    for pattern, ratio in RATIOS.items():
        written = np.zeros((h, w), int)
        counts = []
        for layer in (1, 2, 3):
            out = run_on("semi_layers_gbuffer", inputs, {"pattern": pattern, "layer": layer},
                         backend)
            mine = out["albedo"][..., 0] == 1.0        # killed pixels keep the cleared 0
            written += mine
            counts.append(mine.reshape(h // 2, 2, w // 2, 2).sum(axis=(1, 3)))
        assert written.max() <= 1, f"pattern {pattern}: two layers share a pixel"
        solid = 4 - sum(counts)
        got = [solid] + counts
        want = list(ratio) + [0] * (4 - len(ratio))
        for k in range(4):
            assert (got[k] == want[k]).all(), (pattern, k, got[k])
