"""semi_layers_resolve (TECHNIQUES.md s4, slides 35-37): validation of the example on both of
its targets, every pattern (and the G-buffer write, and the checkerboard resolve) at odd
sizes, exact reconstruction of a constant field, no branching."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen import api
from shadergen.catalog import techniques
from shadergen.target import targets
from shadergen.testing import assert_example_validates, rgba, run_on

EXAMPLE_TARGETS = ("glsl", "opencl", "vulkan")      # examples/semi_transparent.sg's `targets`
# The talk's quality ratios per 2x2 quad (slide 34), in quarters, layer 0 = the solid.
RATIOS = {0: (3, 1), 1: (2, 2), 2: (2, 1, 1), 3: (1, 1, 1, 1)}


@pytest.mark.parametrize("backend", EXAMPLE_TARGETS)
@pytest.mark.parametrize("technique", ["semi_layers_resolve"])
def test_validation_passes(technique, backend):
    assert_example_validates("semi_transparent.sg", technique, backend)


@pytest.mark.parametrize("backend", sorted(targets()))
def test_every_pattern_validates_including_odd_sizes(backend):
    """Patterns the example does not use, and odd sizes (mirrored borders), still match."""
    for technique, params, size in (("semi_layers_resolve", {"pattern": 1}, (33, 17)),
                                    ("semi_layers_resolve", {"pattern": 3}, (17, 33)),
                                    ("semi_layers_gbuffer", {"pattern": 0, "layer": 1}, (16, 16)),
                                    ("semi_checker_resolve", {"phase": 0}, (31, 9))):
        inputs = api.default_inputs(technique, size)
        out = run_on(technique, inputs, params, backend)
        ref = api.run_reference(technique, inputs, params)
        tol = techniques()[technique].tolerance.max_abs
        for name in ref:
            err = np.abs(out[name].astype(np.float64) - ref[name]).max()
            assert err <= tol, (technique, params, name, err)


CONSTANT = np.float16([0.3, 0.7, 1.25]).astype(np.float32)   # exact in the half-float buffer


@pytest.mark.parametrize("backend", sorted(targets()))
def test_layer_reconstruction_is_exact_on_a_constant_field(backend):
    w, h = 12, 10
    const = rgba(np.broadcast_to(CONSTANT, (h, w, 3)))
    mats = {f"layer{k}": rgba(np.full((h, w, 3), 1.0), 0.4) for k in (1, 2, 3)}
    inputs = {"accum": const, "solid": rgba(np.ones((h, w, 3))), **mats}
    for pattern, ratio in RATIOS.items():
        out = run_on("semi_layers_resolve", inputs, {"pattern": pattern}, backend)
        for k in range(len(ratio)):
            # A weighted mean of equal samples: only the division rounds (<= 3 ULP).
            err = np.abs(out[f"light{k}"][..., :3] - CONSTANT) / CONSTANT
            assert err.max() <= 4e-7, (pattern, k, err.max())
        # ... and albedo 1 layers blended over it give the constant back.
        assert np.abs(out["color"][..., :3] - CONSTANT).max() <= 1e-6


@pytest.mark.parametrize("technique", ["semi_layers_resolve"])
def test_reconstruction_has_no_branches(technique):
    """Slide 41: 'no branching needed' -- the generated kernel body has no if / ?: at all."""
    from shadergen.render import render_variant
    for params in [{"pattern": p} for p in RATIOS]:
        src = render_variant(api._variant(technique, "opencl", params))
        body = src[src.index("__kernel"):]
        code = "\n".join(line.split("//")[0] for line in body.splitlines())
        assert "if (" not in code.replace("if (sg_pixel.x >= sg_size.x", "") and "?" not in code
