"""water_gerstner (catalogue section 7, seed slides 78-81): behaviour that can fail --
Gerstner waves with steepness <= 1 never loop (x displacement monotonic along x), the normal
is perpendicular to the surface's finite differences, the waves fade out on the shore.
Validation on every target is tests/test_catalogue.py's."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen.testing import require_runner
from shadergen import api
from shadergen.catalog import techniques
from shadergen.target import targets
from shadergen.techniques.water_gerstner import reference as ref

TARGETS = sorted(targets())   # every backend, each skipped where its runner cannot start
DEFAULTS = {n: p.default for n, p in techniques()["water_gerstner"].params.items()}


def _grid(x, y, depth=10.0):
    """A rest grid at the given coordinates (h, w), deep water unless told."""
    return np.stack(np.broadcast_arrays(x, y, depth, 1.0), -1).astype(np.float64)


def _gerstner(backend, grid, **params):
    out = api.run_technique("water_gerstner", {"grid": grid}, DEFAULTS | params, backend)
    return out["position"].astype(np.float64), out["normal"].astype(np.float64)


# Waves all travelling along x: the worst case for folding along x.
ALONG_X = dict(direction=[0.0, 0.0, 0.0, 0.0])


def _row(n=512):
    x = np.linspace(-10.0, 10.0, n)[None, :].repeat(2, 0)
    return _grid(x, np.zeros_like(x))


def _monotonic(px):
    return bool(np.all(np.diff(px, axis=1) > 0.0))


@pytest.mark.parametrize("backend", TARGETS)
def test_steepness_up_to_one_never_loops(backend):
    require_runner(targets()[backend].runner)
    for q in (0.5, 1.0):
        p, n = _gerstner(backend, _row(), steepness=[q] * 4, **ALONG_X)
        assert _monotonic(p[..., 0]), q
        assert n[..., 2].min() > 0.0, q                  # the surface never faces down
    # the check has teeth: past the declared range (which the api refuses) the same waves
    # loop, shown with the float64 formulas
    g = _row()
    p, _, _ = ref.gerstner(g[..., :2], g[..., 2], DEFAULTS | ALONG_X | {"steepness": [3.0] * 4})
    assert not _monotonic(p[..., 0])


def _off_perpendicular(p, n):
    """Largest |N . dP| / |dP| over central differences of the positions along x and y."""
    dx = p[1:-1, 2:, :3] - p[1:-1, :-2, :3]
    dy = p[2:, 1:-1, :3] - p[:-2, 1:-1, :3]
    nn = n[1:-1, 1:-1, :3]
    return max(float(np.max(np.abs(np.sum(nn * d, -1)) / np.linalg.norm(d, axis=-1)))
               for d in (dx, dy))


def _fine_grid(h=0.01):
    x, y = np.meshgrid(-3.0 + h * np.arange(160), 1.0 + h * np.arange(96))
    return _grid(x, y)


@pytest.mark.parametrize("backend", TARGETS)
def test_normal_is_perpendicular_to_the_surface(backend):
    require_runner(targets()[backend].runner)
    # Central differences over 2 h = 0.02 m err by (w h)^2 / 6 ~ 1e-5 relative, float32
    # positions by ~2e-6 m / 0.02 m = 1e-4; a wrong normal is off by its tilt.
    p, n = _gerstner(backend, _fine_grid(), exact_normal=True)
    assert np.allclose(np.linalg.norm(n[..., :3], axis=-1), 1.0, atol=1e-5)
    assert _off_perpendicular(p, n) < 1e-3
    wrong = n * [-1.0, 1.0, 1.0, 1.0]                    # a sign slip in N.x fails
    assert _off_perpendicular(p, wrong / np.linalg.norm(wrong[..., :3], axis=-1)[..., None]) > 1e-2
    # Finch's eq. 12 is exact for one wave and drops the products between waves
    p1, n1 = _gerstner(backend, _fine_grid(), waves=1, exact_normal=False)
    assert _off_perpendicular(p1, n1) < 1e-3
    p4, n4 = _gerstner(backend, _fine_grid(), exact_normal=False)
    assert _off_perpendicular(p4, n4) > 1e-2


@pytest.mark.parametrize("backend", TARGETS)
def test_waves_fade_out_on_the_shore(backend):
    require_runner(targets()[backend].runner)
    x = np.linspace(-5.0, 5.0, 64)[None, :].repeat(8, 0)
    y = np.linspace(-1.0, 1.0, 8)[:, None].repeat(64, 1)
    depth = np.where(x < 0.0, 10.0, -0.5)                # land on the right
    p, n = _gerstner(backend, _grid(x, y, depth))
    land = x > 0.0
    assert np.array_equal(p[land][:, :3], _grid(x, y, 0.0)[land][:, :3].astype(np.float32))
    assert np.all(n[land][:, :3] == [0.0, 0.0, 1.0])
    assert np.all(p[land][:, 3] == 0.0) and np.all(p[~land][:, 3] == 1.0)
    assert np.abs(p[~land][:, 2]).max() > 0.2            # open water moves


@pytest.mark.parametrize("backend", sorted(targets()))
def test_time_at_the_end_of_its_range_validates(backend):
    """Regression (#16): t = 600 s, the range's end, within the tolerance (the temporal phase
    reduced modulo 2 pi in double-float; float32's own phi t erred 1.1e-4 in position)."""
    require_runner(targets()[backend].runner)
    top = techniques()["water_gerstner"].params["time"].range[1]
    r = api.validate_technique("water_gerstner", {"time": top}, backends=[backend],
                               size=(300, 200))
    (b,) = r.backends
    assert b.status == "ok", {k: m.max_abs for k, m in b.metrics.items()}
    assert max(m.max_abs for m in b.metrics.values()) < 1e-5


@pytest.mark.parametrize("backend", TARGETS)
def test_sixteen_waves_with_their_own_steepness_validate(backend):
    """Any number of waves up to the declared 16, each with its own steepness (slide 79's
    per-wave "roughness"): within the tolerance on every backend, and the steepness is per
    wave: the sharpest single wave of the set (steepness 1, the others 0) moves x, changing
    only another wave's steepness moves x elsewhere."""
    require_runner(targets()[backend].runner)
    r = api.validate_technique("water_gerstner", {"waves": 16, "exact_normal": True},
                               backends=[backend], size=(96, 64))
    (b,) = r.backends
    assert b.status == "ok", {k: m.max_abs for k, m in b.metrics.items()}
    flat = [0.0] * 16
    g = _row(64)
    base, _ = _gerstner(backend, g, waves=16, steepness=flat)
    assert np.abs(base[..., 0] - g[..., 0]).max() < 1e-6     # no steepness: x stays put
    for i in (0, 15):
        one = flat[:i] + [1.0] + flat[i + 1:]
        p, _ = _gerstner(backend, g, waves=16, steepness=one)
        want, _, _ = ref.gerstner(g[..., :2], g[..., 2], DEFAULTS | {"waves": 16,
                                                                      "steepness": one})
        assert np.abs(p[..., :3] - want).max() < 5e-5
        assert np.abs(p[..., 0] - g[..., 0]).max() > 1e-3    # this wave alone moves x


def test_a_list_shorter_than_waves_is_a_located_error(tmp_path):
    from shadergen.dsl import check_file
    from shadergen.errors import ShadergenError
    f = tmp_path / "short.sg"
    f.write_text("material m : water {\n  geometry = water_gerstner(waves: 3, "
                 "amplitude: [0.3m, 0.2m])\n}\nscene s { use m  targets glsl }\n")
    with pytest.raises(ShadergenError) as e:
        check_file(f)
    text = str(e.value)
    assert "short.sg:2:" in text and [d.code for d in e.value.diagnostics] == ["E-length"] \
        and "waves = 3" in text
    with pytest.raises(ShadergenError):
        api.run_technique("water_gerstner", {"grid": _row(4)}, {"waves": 5,
                                                                "amplitude": [0.1] * 4}, "glsl")
