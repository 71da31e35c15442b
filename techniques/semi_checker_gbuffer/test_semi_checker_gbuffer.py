"""semi_checker_gbuffer (TECHNIQUES.md s4, slides 38-41): validation of the example on both of
its targets, the checkerboard write (the phase and the coverage only, albedo 1); and that the
example scene uses every semi-transparent technique."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen.catalog import techniques
from shadergen.target import targets
from shadergen.techniques._testing.semi_sheets import full_coverage
from shadergen.testing import assert_example_validates, example_report, run_on

EXAMPLE_TARGETS = ("glsl", "opencl", "vulkan")      # examples/semi_transparent.sg's `targets`
SEMI = ("semi_checker_gbuffer", "semi_checker_light", "semi_checker_resolve",
        "semi_layers_gbuffer", "semi_layers_resolve", "semi_bilateral_upscale")


def test_the_example_uses_every_semi_technique():
    used = {c.technique for c in example_report("semi_transparent.sg", "glsl").cases}
    assert set(SEMI) <= used
    assert {t for t in techniques() if t.startswith("semi_")} == set(SEMI)


@pytest.mark.parametrize("backend", EXAMPLE_TARGETS)
@pytest.mark.parametrize("technique", ["semi_checker_gbuffer"])
def test_validation_passes(technique, backend):
    assert_example_validates("semi_transparent.sg", technique, backend)


@pytest.mark.parametrize("backend", sorted(targets()))
def test_checkerboard_write_is_the_phase_and_coverage_only(backend):
    w, h = 10, 6
    inputs = full_coverage(w, h)
    inputs["surface_normal"][:, :3, 3] = 0.0         # not covered in the first 3 columns
    for phase in (0, 1):
        out = run_on("semi_checker_gbuffer", inputs, {"phase": phase}, backend)
        yy, xx = np.mgrid[0:h, 0:w]
        want = (((xx + yy) & 1) == phase) & (xx >= 3)
        assert ((out["albedo"][..., 0] == 1.0) == want).all()
        assert np.allclose(out["albedo"][want, :3], 1.0)       # albedo 1 on the surface
