"""jitter_disk_blur (seed slides 6-7), and the jitter_shadows example as a whole: the scene
validates on its backends, the disc tables' properties, the pixel hash, and behaviour that
can fail -- radius 0 returning the texels, tables and rotations changing the result."""
from __future__ import annotations

import math

import numpy as np
import pytest

from shadergen import api
from shadergen.catalog import techniques
from shadergen.docgen import sections
from shadergen.reference.pixels import pixel_hash
from shadergen.tables import jitter as jt
from shadergen.target import targets
from shadergen.testing import EXAMPLES, require_runner

# Every technique of the section (docs sections.toml: its categories) is in the example.
SECTION = next(s for s in sections() if s["slug"] == "jitter_shadows")
TECHNIQUES = sorted(n for n, t in techniques().items() if t.category in SECTION["categories"])
BACKENDS = ["glsl", "opencl", "vulkan"]          # the example scene's targets
SIZE = (96, 64)            # not square: a swapped x/y shows up


def _runners():
    for b in BACKENDS:
        require_runner(b)


# -- validation ---------------------------------------------------------------------------

def test_the_example_scene_validates_on_both_backends():
    _runners()
    report = api.validate_file(EXAMPLES / "jitter_shadows.sg")
    assert report.ok, report.failures
    assert sorted({c.technique for c in report.cases}) == sorted(TECHNIQUES)
    assert report.ran == len(BACKENDS) * len(report.cases) and all(
        b.status == "ok" for c in report.cases for b in c.backends)


# -- tables -------------------------------------------------------------------------------

def _min_distance(p: np.ndarray) -> float:
    d = np.hypot(*(p[:, None, :] - p[None, :, :]).transpose(2, 0, 1))
    return float(d[np.triu_indices(len(p), 1)].min())


@pytest.mark.parametrize("n", [4, 8, 12, 16, 32])
def test_poisson_table_keeps_its_minimum_distance(n):
    p = jt.disk_table(n, "poisson")
    assert p.shape == (n, 2) and np.all(np.hypot(p[:, 0], p[:, 1]) <= 1.0)
    d = _min_distance(p)
    assert d >= jt.poisson_min_distance(n) - 1e-6          # float32 rounding of the table
    assert d >= 0.6 * jt.poisson_bound(n)                  # a good table, not just any darts
    assert np.array_equal(jt._poisson.__wrapped__(n)[0].astype(np.float32), p)  # deterministic


@pytest.mark.parametrize("n", [4, 9, 16, 32])
def test_uniform_table_has_equal_area_per_point(n):
    """Vogel spiral: exactly i points inside the circle of radius sqrt(i / n)."""
    r = np.hypot(*jt.disk_table(n, "uniform").T)
    for i in range(1, n + 1):
        assert np.count_nonzero(r < math.sqrt(i / n)) == i


def test_pixel_hash_is_exact_in_float32():
    """The hash the shaders compute in float32 equals the float64 one up to 2048 pixels."""
    x, y = np.meshgrid(np.arange(0, 2048, 7.0), np.arange(0, 2048, 11.0))
    f32 = x.astype(np.float32) * np.float32(3092 / 4096) + y.astype(np.float32) * np.float32(2334 / 4096)
    assert np.array_equal(f32 - np.floor(f32), pixel_hash(x, y))
    assert 0.4 < pixel_hash(x, y).mean() < 0.6


# -- rotating disk ------------------------------------------------------------------------

@pytest.mark.parametrize("target", sorted(targets()))
def test_disk_blur_at_radius_zero_returns_the_texels(target):
    """Every tap at the texel centre: bilinear filtering returns the texel itself."""
    require_runner(targets()[target].runner)
    inputs = api.default_inputs("jitter_disk_blur", SIZE)
    out = api.run_technique("jitter_disk_blur", inputs, {"radius": 0.0}, backend=target)
    assert np.max(np.abs(out["blurred"] - inputs["light"])) < 1e-6


def test_disk_tables_and_rotations_change_the_result():
    _runners()
    inputs = api.default_inputs("jitter_disk_blur", SIZE)
    outs = [api.run_technique("jitter_disk_blur", inputs, p, backend="opencl")["blurred"]
            for p in ({}, {"poisson": False}, {"noise_rotation": True})]
    for i in range(3):
        for j in range(i + 1, 3):
            assert np.max(np.abs(outs[i] - outs[j])) > 0.05
    # and a blur: the light buffer's hard checker edges lose contrast
    assert np.std(np.diff(outs[0][..., 0], axis=1)) < 0.7 * np.std(np.diff(inputs["light"][..., 0], axis=1))
