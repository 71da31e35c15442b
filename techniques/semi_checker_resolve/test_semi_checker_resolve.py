"""semi_checker_resolve (TECHNIQUES.md s4, slides 39-41): validation of the example on both of
its targets, exact reconstruction of constant and linear fields, no branching."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen import api
from shadergen.target import targets
from shadergen.testing import assert_example_validates, rgba, run_on

EXAMPLE_TARGETS = ("glsl", "opencl", "vulkan")      # examples/semi_transparent.sg's `targets`


@pytest.mark.parametrize("backend", EXAMPLE_TARGETS)
@pytest.mark.parametrize("technique", ["semi_checker_resolve"])
def test_validation_passes(technique, backend):
    assert_example_validates("semi_transparent.sg", technique, backend)


CONSTANT = np.float16([0.3, 0.7, 1.25]).astype(np.float32)   # exact in the half-float buffer


@pytest.mark.parametrize("backend", sorted(targets()))
def test_checker_reconstruction_is_exact_on_constant_and_linear_fields(backend):
    w, h = 16, 12
    surface = rgba(np.full((h, w, 3), 0.5), 0.5)
    const = rgba(np.broadcast_to(CONSTANT, (h, w, 3)))
    out = run_on("semi_checker_resolve", {"accum": const, "surface": surface}, {}, backend)
    assert (out["light"][..., :3] == CONSTANT).all()
    assert (out["background"][..., :3] == CONSTANT).all()
    # A field linear in x and y: the cross mean equals the centre away from the border.
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    ramp = rgba(np.stack([xx / 16, yy / 16, (xx + yy) / 32], -1))
    out = run_on("semi_checker_resolve", {"accum": ramp, "surface": surface}, {}, backend)
    inner = (slice(1, -1), slice(1, -1), slice(0, 3))
    assert np.abs(out["light"][inner] - ramp[inner]).max() <= 1e-6
    assert np.abs(out["background"][inner] - ramp[inner]).max() <= 1e-6


@pytest.mark.parametrize("technique", ["semi_checker_resolve"])
def test_reconstruction_has_no_branches(technique):
    """Slide 41: 'no branching needed' -- the generated kernel body has no if / ?: at all."""
    from shadergen.render import render_variant
    for params in [{}]:
        src = render_variant(api._variant(technique, "opencl", params))
        body = src[src.index("__kernel"):]
        code = "\n".join(line.split("//")[0] for line in body.splitlines())
        assert "if (" not in code.replace("if (sg_pixel.x >= sg_size.x", "") and "?" not in code
