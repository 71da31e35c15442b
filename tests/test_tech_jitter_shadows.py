"""Jittering, soft shadows and simple transparency (catalogue sections 1-2, seed slides
6-20): validation on both backends, the sample tables' properties, and behaviour that can
fail -- screen-door coverage levels, the kill before any fetch, the edge-AA hint blending the
dither, the alternating patterns covering the footprint, shadows softening with the jitter."""
from __future__ import annotations

import math

import numpy as np
import pytest

from shadergen.testing import EXAMPLES, require_runner
from shadergen import api
from shadergen.tables import jitter as jt
from shadergen.reference.pixels import pattern_index, pixel_hash
from shadergen.reference.shadows import compare_margin
from shadergen.render import render_variant

TECHNIQUES = ["jitter_disk_blur", "jitter_alt_blur", "shadow_dp_pcf", "screen_door", "edge_aa"]
BACKENDS = ["glsl", "opencl"]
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
    assert report.ran == 2 * len(report.cases) and all(
        b.status == "ok" for c in report.cases for b in c.backends)


@pytest.mark.parametrize("params", [{"patterns": 3, "taps": 5, "poisson": False},
                                    {"patterns": 8, "taps": 2}, {"patterns": 1, "taps": 6}])
def test_alternating_pattern_counts_validate(params):
    """Other K x M than the example's: the pattern picked per pixel matches the reference."""
    _runners()
    case = api.validate_technique("jitter_alt_blur", params, backends=BACKENDS, size=(40, 24))
    assert case.ok, {b.target: {k: m.max_abs for k, m in b.metrics.items()}
                     for b in case.backends}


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


@pytest.mark.parametrize("k,m,kind", [(2, 4, "square_ring"), (4, 4, "square_ring"),
                                      (3, 5, "poisson"), (8, 2, "uniform"), (1, 6, "poisson")])
def test_the_patterns_together_cover_the_footprint_once(k, m, kind):
    table = jt.alternating_table(k, m, kind)
    foot = jt.square_ring(k) if kind == "square_ring" else jt.disk_table(k * m, kind)
    got = sorted(map(tuple, np.round(table.reshape(-1, 2), 6)))
    assert got == sorted(map(tuple, np.round(foot, 6)))        # every point, each once
    if k > 1 and m >= 4:   # each pattern spans all directions: its taps' mean is near 0
        assert np.all(np.hypot(*table.mean(1).T) < 0.5 * np.hypot(*table.reshape(-1, 2).T).mean())


def test_two_square_ring_patterns_are_slide_11s_gpcfjitter():
    """gPCFJitter1/2 of slide 11: Index 0 = plus, Index 1 = cross."""
    j1 = [(0.5, 0.0, -0.5, 0.0), (0.5, 0.5, -0.5, -0.5)]
    j2 = [(0.0, 0.5, 0.0, -0.5), (0.5, -0.5, -0.5, 0.5)]
    t = jt.alternating_table(2, 4, "square_ring")
    for index in (0, 1):
        slide = {j1[index][:2], j1[index][2:], j2[index][:2], j2[index][2:]}
        assert set(map(tuple, t[index] + 0.0)) == slide


@pytest.mark.parametrize("k", [2, 3, 4, 8])
def test_neighbouring_pixels_hold_every_pattern(k):
    x, y = np.meshgrid(np.arange(16), np.arange(16))
    pat = pattern_index(x, y, k)                                 # the reference's rule
    assert np.array_equal(pat, (x + y * jt.pattern_stride(k)) % k)   # the template's table
    if k == 2:
        assert np.array_equal(pat, (x + y) % 2)                 # slide 11's checkerboard
    for row in pat:
        assert all(len(set(row[i:i + k])) == k for i in range(16 - k))
    if k == 4:
        blocks = pat.reshape(8, 2, 8, 2).transpose(0, 2, 1, 3).reshape(64, 4)
        assert all(sorted(b) == [0, 1, 2, 3] for b in blocks)


def test_pixel_hash_is_exact_in_float32():
    """The hash the shaders compute in float32 equals the float64 one up to 2048 pixels."""
    x, y = np.meshgrid(np.arange(0, 2048, 7.0), np.arange(0, 2048, 11.0))
    f32 = x.astype(np.float32) * np.float32(3092 / 4096) + y.astype(np.float32) * np.float32(2334 / 4096)
    assert np.array_equal(f32 - np.floor(f32), pixel_hash(x, y))
    assert 0.4 < pixel_hash(x, y).mean() < 0.6


# -- rotating disk ------------------------------------------------------------------------

def test_disk_blur_at_radius_zero_returns_the_texels():
    """Every tap at the texel centre: bilinear filtering returns the texel itself."""
    _runners()
    inputs = api.default_inputs("jitter_disk_blur", SIZE)
    for b in BACKENDS:
        out = api.run_technique("jitter_disk_blur", inputs, {"radius": 0.0}, backend=b)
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


# -- soft shadows -------------------------------------------------------------------------

@pytest.mark.parametrize("size", [SIZE, (128, 128)])
def test_shadow_inputs_keep_depth_tests_off_their_discontinuity(size):
    """What the tolerance relies on: every depth test is far from a float32 tie."""
    inputs = api.default_inputs("shadow_dp_pcf", size)
    for params in ({"patterns": 2, "jitter_distance": 0.003}, {"patterns": 4, "jitter_distance": 0.008}):
        values = {"bias": 0.03, "far": 4.0, "light_pos": [0.0, 0.0, 0.0]} | params
        assert compare_margin(inputs, values) > 1e-5


def test_shadows_soften_with_the_jitter_and_use_both_paraboloids():
    _runners()
    inputs = api.default_inputs("shadow_dp_pcf", (128, 64))
    partial = []
    for params in ({"jitter_distance": 0.0}, {"jitter_distance": 0.003},
                   {"jitter_distance": 0.008, "patterns": 4}):
        for b in BACKENDS:
            v = api.run_technique("shadow_dp_pcf", inputs, params, backend=b)["shadow"][..., 0]
            assert v.min() == 0.0 and v.max() == 1.0
            for half in (v[:, :64], v[:, 64:]):             # floor (front) and ceiling (back)
                assert np.mean(half < 0.5) > 0.02
        partial.append(np.mean((v > 0) & (v < 1)))
    assert partial[0] < partial[1] < partial[2]


# -- screen door --------------------------------------------------------------------------

def _alpha_blocks(fade: float = 1.0):
    """32x32 alpha map, one 2x2 block per 8-bit alpha k / 255 (k = 0..255)."""
    k = np.arange(256).reshape(16, 16)
    alpha = np.kron(k, np.ones((2, 2))) / 255.0
    return {"alpha_map": alpha[..., None], "albedo": np.full((32, 32, 3), 0.5)}, k / 255.0


@pytest.mark.parametrize("fade", [1.0, 0.5])
def test_screen_door_gives_exactly_the_five_coverage_levels(fade):
    _runners()
    inputs, alpha = _alpha_blocks()
    a = np.float32(alpha) * np.float32(fade)
    want = np.select([a <= 0, a < np.float32(0.26), a < np.float32(0.51), a < np.float32(0.76)],
                     [0.0, 0.25, 0.5, 0.75], 1.0)
    for b in BACKENDS:
        g = api.run_technique("screen_door", inputs, {"fade": fade}, backend=b)["gbuffer"]
        cover = g[..., 3].reshape(16, 2, 16, 2).mean(axis=(1, 3))
        assert np.array_equal(cover, want), b
        assert set(np.unique(cover)) == ({0.0, 0.25, 0.5, 0.75, 1.0} if fade == 1.0 else
                                         {0.0, 0.25, 0.5})
        kept = g[..., 3] > 0
        assert np.all(g[kept, :3] == np.float32(np.round(0.5 * 255) / 255))
        assert np.all(g[~kept] == 0)
        # at 25 % the one pixel kept is (even, even): threshold 0.0 at index 0
        quarter = np.argwhere(cover == 0.25)[0] * 2
        assert kept[quarter[0], quarter[1]] and kept[quarter[0]:quarter[0] + 2,
                                                      quarter[1]:quarter[1] + 2].sum() == 1


@pytest.mark.parametrize("backend", BACKENDS)
def test_screen_door_kills_before_any_other_fetch(backend):
    src = render_variant(api._variant("screen_door", backend, None))
    kill = src.index("SG_KILL;")                  # the body's kill (the prelude #defines it)
    assert src.index("alpha_map, sg_pixel") < kill < src.index("albedo, sg_pixel")


# -- edge AA ------------------------------------------------------------------------------

def _dithered_leaf():
    """48x48: a flat wall (colour 0) with a screen-door leaf (colour 1) on the same depth and
    normal, three bands of alpha 0.2 / 0.4 / 0.6: only the flag tells the dither apart."""
    from shadergen.tables.dither import screen_door_kept
    x, y = np.meshgrid(np.arange(48), np.arange(48))
    alpha = np.array([0.2, 0.4, 0.6])[np.minimum(y // 16, 2)]
    flag = screen_door_kept(x, y, alpha).astype(float)
    nd = np.zeros((48, 48, 4))
    nd[..., 2], nd[..., 3] = 1.0, 3.0
    return {"color": np.repeat(flag[..., None], 3, -1), "normal_depth": nd,
            "flags": flag[..., None]}, flag


def test_edge_aa_hint_blends_the_dither_into_its_coverage():
    _runners()
    inputs, flag = _dithered_leaf()
    for b in BACKENDS:
        hinted = api.run_technique("edge_aa", inputs, {"hint": True}, backend=b)
        plain = api.run_technique("edge_aa", inputs, {"hint": False}, backend=b)
        assert np.array_equal(plain["color"][..., 0], flag)           # no edges: untouched
        assert np.all(plain["edges"][..., 0] == 0)
        for band, cover in enumerate((0.25, 0.5, 0.75)):
            inner = hinted["color"][16 * band + 2:16 * band + 14, 2:46, 0]
            assert np.max(np.abs(inner - cover)) < 1e-6, (b, band)


def test_edge_aa_blurs_real_depth_and_normal_edges_without_the_hint():
    _runners()
    inputs = api.default_inputs("edge_aa", SIZE)
    out = api.run_technique("edge_aa", inputs, {"hint": False}, backend="glsl")
    e = out["edges"][..., 0]
    z = inputs["normal_depth"][..., 3]
    jump = np.zeros(z.shape, bool)
    jump[:, 1:] |= np.abs(np.diff(z, axis=1)) > 0.2
    assert np.all(e[jump] == 1.0) and 0 < np.mean(e) < 0.2
