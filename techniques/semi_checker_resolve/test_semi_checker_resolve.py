"""semi_checker_resolve (TECHNIQUES.md s4, slides 39-41): validation of the example on both of
its targets, exact reconstruction of constant and linear fields, no branching."""
from __future__ import annotations

import functools

import numpy as np
import pytest

from shadergen import api
from shadergen.catalog import techniques
from shadergen.target import targets
from shadergen.testing import EXAMPLES, require_runner

EXAMPLE_TARGETS = ("glsl", "opencl")      # examples/semi_transparent.sg's `targets`


@functools.cache
def _report(backend: str):
    return api.validate_file(EXAMPLES / "semi_transparent.sg", backends=[backend])


def _run(technique, inputs, params, backend):
    """Run with `inputs` in declaration order (it is the kernel's argument order)."""
    require_runner(targets()[backend].runner)
    ordered = {n: inputs[n] for n in techniques()[technique].inputs}
    return api.run_technique(technique, ordered, params, backend=backend)


def _rgba(rgb, a=1.0):
    rgb = np.asarray(rgb, np.float32)
    return np.concatenate([rgb, np.full(rgb.shape[:2] + (1,), a, np.float32)], -1)


@pytest.mark.parametrize("backend", EXAMPLE_TARGETS)
@pytest.mark.parametrize("technique", ["semi_checker_resolve"])
def test_validation_passes(technique, backend):
    require_runner(backend)
    cases = [c for c in _report(backend).cases if c.technique == technique]
    assert cases, f"examples/semi_transparent.sg does not use {technique}"
    for c in cases:
        (b,) = c.backends
        assert b.status == "ok", (c.material, b.status, b.reason,
                                  {k: m.max_abs for k, m in b.metrics.items()})


CONSTANT = np.float16([0.3, 0.7, 1.25]).astype(np.float32)   # exact in the half-float buffer


@pytest.mark.parametrize("backend", sorted(targets()))
def test_checker_reconstruction_is_exact_on_constant_and_linear_fields(backend):
    w, h = 16, 12
    surface = _rgba(np.full((h, w, 3), 0.5), 0.5)
    const = _rgba(np.broadcast_to(CONSTANT, (h, w, 3)))
    out = _run("semi_checker_resolve", {"accum": const, "surface": surface}, {}, backend)
    assert (out["light"][..., :3] == CONSTANT).all()
    assert (out["background"][..., :3] == CONSTANT).all()
    # A field linear in x and y: the cross mean equals the centre away from the border.
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    ramp = _rgba(np.stack([xx / 16, yy / 16, (xx + yy) / 32], -1))
    out = _run("semi_checker_resolve", {"accum": ramp, "surface": surface}, {}, backend)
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
