"""semi_checker_gbuffer (TECHNIQUES.md s4, slides 38-41): validation of the example on both of
its targets, the checkerboard write (the phase and the coverage only, albedo 1); and that the
example scene uses every semi-transparent technique."""
from __future__ import annotations

import functools

import numpy as np
import pytest

from shadergen import api
from shadergen.catalog import techniques
from shadergen.target import targets
from shadergen.testing import EXAMPLES, require_runner

EXAMPLE_TARGETS = ("glsl", "opencl")      # examples/semi_transparent.sg's `targets`
SEMI = ("semi_checker_gbuffer", "semi_checker_resolve", "semi_layers_gbuffer",
        "semi_layers_resolve", "semi_bilateral_upscale")


@functools.cache
def _report(backend: str):
    return api.validate_file(EXAMPLES / "semi_transparent.sg", backends=[backend])


def _run(technique, inputs, params, backend):
    """Run with `inputs` in declaration order (it is the kernel's argument order)."""
    require_runner(targets()[backend].runner)
    ordered = {n: inputs[n] for n in techniques()[technique].inputs}
    return api.run_technique(technique, ordered, params, backend=backend)


def test_the_example_uses_every_semi_technique():
    used = {c.technique for c in _report("glsl").cases}
    assert set(SEMI) <= used
    assert {t for t in techniques() if t.startswith("semi_")} == set(SEMI)


@pytest.mark.parametrize("backend", EXAMPLE_TARGETS)
@pytest.mark.parametrize("technique", ["semi_checker_gbuffer"])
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
def test_checkerboard_write_is_the_phase_and_coverage_only(backend):
    w, h = 10, 6
    inputs = _full_coverage(w, h)
    inputs["surface_normal"][:, :3, 3] = 0.0         # not covered in the first 3 columns
    for phase in (0, 1):
        out = _run("semi_checker_gbuffer", inputs, {"phase": phase}, backend)
        yy, xx = np.mgrid[0:h, 0:w]
        want = (((xx + yy) & 1) == phase) & (xx >= 3)
        assert ((out["albedo"][..., 0] == 1.0) == want).all()
        assert np.allclose(out["albedo"][want, :3], 1.0)       # albedo 1 on the surface
