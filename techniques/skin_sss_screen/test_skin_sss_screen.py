"""Screen-space subsurface scattering (catalogue section 5, seed slides 61-63): the profile's
normalisation, the taps covering the annulus, the mask keeping light from outside the skin out,
the weights normalised, red scattering further and the kernel following the depth.
Validation on every target is covered by tests/test_catalogue.py and the example scene
(techniques/skin_ksk_specular/test_skin_ksk_specular.py)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from shadergen.testing import require_runner
from shadergen import api
from shadergen.catalog import techniques
from shadergen.tables.skin import SKIN_PROFILE
from shadergen.target import targets
from shadergen.techniques.skin_sss_screen import reference as sx


def test_the_profile_is_gpu_gems_table_14_1_and_integrates_to_one_per_channel():
    variances = [v for v, _ in SKIN_PROFILE]
    assert variances == [0.0064, 0.0484, 0.187, 0.567, 1.99, 7.41]
    assert [w for _, w in SKIN_PROFILE] == [          # TECHNIQUES.md's table, row by row
        (0.233, 0.455, 0.649), (0.100, 0.336, 0.344), (0.118, 0.198, 0.0),
        (0.113, 0.007, 0.007), (0.358, 0.004, 0.0), (0.078, 0.0, 0.0)]
    assert np.allclose(sx.WEIGHTS.sum(0), 1.0, atol=1e-12)              # weights sum to 1
    r = np.linspace(0.0, 40.0, 400001)                                  # 2 pi int r R(r) dr
    integral = np.trapezoid(2 * np.pi * r[:, None] * sx.profile(r), r, axis=0)
    assert np.allclose(integral, 1.0, atol=1e-6)
    for a in (0.3, 1.0, 3.0):                                           # the centre cell's mass
        k = r <= a
        part = np.trapezoid(2 * np.pi * r[k, None] * sx.profile(r[k]), r[k], axis=0)
        assert np.allclose(sx.profile_mass(a), part, atol=1e-6)
    # red scatters furthest: its mass outside 1 mm is the largest
    outside = 1.0 - sx.profile_mass(1.0)
    assert outside[0] > outside[1] > outside[2]


@pytest.mark.parametrize("patterns,poisson", [(1, False), (2, False), (4, True)])
def test_the_taps_cover_the_annulus_with_equal_areas(patterns, poisson):
    taps = sx.sss_taps(patterns, poisson)
    r = np.hypot(taps[..., 0], taps[..., 1])
    assert taps.shape == (patterns, 8, 2) and np.all((r >= 1 / 3 - 1e-7) & (r <= 1 + 1e-7))
    # the unit-disc tables stay off the centre (the template divides by |d|^2)
    from shadergen.tables.jitter import alternating_table
    disc = alternating_table(patterns, 8, "poisson" if poisson else "uniform")
    assert np.min(np.hypot(disc[..., 0], disc[..., 1])) > 0.05
    if not poisson:   # Vogel: equal areas stay equal, r'^2 = 1/9 + 8/9 (i + 0.5) / n in turn
        n = 8 * patterns
        assert np.allclose(np.sort(r.ravel() ** 2), 1 / 9 + 8 / 9 * (np.arange(n) + 0.5) / n,
                           atol=1e-6)


def _sss_inputs(light_rgb, skin, depth=4.0):
    """A light buffer with the skin bit set where `skin`, its skin-premultiplied copy (what
    skin_sss_premask writes), a constant-depth buffer."""
    h, w = skin.shape
    code = (np.full((h, w), 100) & ~1) | skin.astype(int)
    light = np.concatenate([light_rgb, (code / 255.0)[..., None]], -1)
    m = skin.astype(float)[..., None]
    masked = np.concatenate([light_rgb * m, m], -1)
    d = np.zeros((h, w, 4))
    d[..., 0] = depth
    return {"light": light, "masked": masked, "depth": d}


@pytest.mark.parametrize("exact", [False, True])
@pytest.mark.parametrize("backend", sorted(targets()))
def test_sss_keeps_light_from_outside_the_skin_out(backend, exact):
    """Change every non-skin texel to something else: no skin pixel may change, yet taps of
    skin pixels do land on non-skin texels (so the mask has work to do)."""
    require_runner(targets()[backend].runner)
    h, w = 32, 48
    y, x = np.mgrid[0:h, 0:w]
    skin = (x - 20) ** 2 + (y - 16) ** 2 < 12 ** 2
    rng = np.random.default_rng(3)
    rgb = rng.uniform(0.2, 1.0, (h, w, 3))
    other = np.where(skin[..., None], rgb, 40.0)
    params = {"radius": 8.0, "world_per_mm": 0.05, "max_radius": 16.0, "exact": exact}
    a = _sss_inputs(rgb, skin)
    b = _sss_inputs(other, skin)
    oa = api.run_technique("skin_sss_screen", a, params, backend=backend)["scattered"]
    ob = api.run_technique("skin_sss_screen", b, params, backend=backend)["scattered"]
    assert np.max(np.abs(oa - ob)[skin]) < 1e-6, backend
    assert np.allclose(ob[~skin][:, :3], other[~skin], rtol=1e-3)       # passes through (half)
    # without the mask the far-away 40s would be pulled in: the reference with every bit set
    unmasked = _sss_inputs(other, np.ones_like(skin))
    ref = api.run_reference("skin_sss_screen", unmasked, params)["scattered"]
    assert np.max(ref[skin][:, :3]) > 2.0


@pytest.mark.parametrize("exact", [False, True])
@pytest.mark.parametrize("backend", sorted(targets()))
def test_sss_weights_are_normalised_a_constant_light_stays_constant(backend, exact):
    require_runner(targets()[backend].runner)
    h, w = 24, 40
    skin = np.ones((h, w), bool)
    skin[:, 30:] = False
    rgb = np.broadcast_to([0.5, 0.25, 0.75], (h, w, 3)).copy()
    out = api.run_technique("skin_sss_screen", _sss_inputs(rgb, skin), {"exact": exact},
                            backend=backend)["scattered"]
    assert np.allclose(out[..., :3], rgb, atol=2e-6), backend


def _impulse_response(out, base):
    """(share of the response outside the impulse texel per channel, mean distance in pixels
    of the red response outside it)."""
    h, w = out.shape[:2]
    y, x = np.mgrid[0:h, 0:w]
    e = np.abs(out[..., :3] - base)
    e = np.where(e > 1e-5, e, 0.0)                 # float32 noise of the untouched pixels
    cy, cx = h // 2, w // 2
    e_out = e.copy()
    e_out[cy, cx] = 0.0
    dist = np.hypot(x - cx, y - cy)
    return e_out.sum((0, 1)) / e.sum((0, 1)), float(np.sum(e_out[..., 0] * dist) / np.sum(e_out[..., 0]))


@pytest.mark.parametrize("exact", [False, True])
def test_sss_red_scatters_further_and_the_kernel_shrinks_with_distance(exact):
    """An impulse of light on skin: red spreads out of the texel, blue (0.0064 mm^2 and
    0.0484 mm^2 Gaussians) stays; twice as far away (depth 8 instead of 4) the red response
    lies half as many pixels out."""
    require_runner("opencl")
    h, w = 48, 48
    skin = np.ones((h, w), bool)
    rgb = np.full((h, w, 3), 0.125)                # exact in the float16 light buffer
    rgb[h // 2, w // 2] = 1.0
    params = {"radius": 8.0, "world_per_mm": 0.05, "max_radius": 64.0, "patterns": 1,
              "exact": exact}
    near = api.run_technique("skin_sss_screen", _sss_inputs(rgb, skin, 4.0), params,
                             backend="opencl")["scattered"]
    far = api.run_technique("skin_sss_screen", _sss_inputs(rgb, skin, 8.0), params,
                            backend="opencl")["scattered"]
    share, d_near = _impulse_response(near, 0.125)
    assert share[0] > 0.1 and share[0] > share[1] > share[2] and share[2] < 1e-3
    _, d_far = _impulse_response(far, 0.125)
    assert d_near > 2.0 and 0.4 < d_far / d_near < 0.6, (d_near, d_far)


def test_sss_radius_follows_the_depth_slope():
    """A depth ramp across x widens each pixel's surface footprint: fewer pixels per mm in x
    than in y; a depth discontinuity inside a 2x2 quad collapses the kernel there (ddx is
    huge), and farther surfaces get fewer pixels per mm."""
    h, w = 8, 8
    x = np.arange(w, dtype=float)
    depth = np.zeros((h, w, 4))
    depth[..., 0] = 4.0 + 0.2 * x
    vals = {n: p.default for n, p in techniques()["skin_sss_screen"].params.items()}
    r, ppm = sx.sss_radius(depth, vals, h)
    s = 4.0 * 2 * math.tan(math.radians(20)) / h
    assert np.allclose(ppm[..., 1] / ppm[..., 0],
                       np.hypot(depth[..., 0] * s / 4.0, 0.2) / (depth[..., 0] * s / 4.0))
    depth[:, 5:, 0] += 10.0                       # a silhouette inside the quad of columns 4, 5
    _, ppm2 = sx.sss_radius(depth, vals, h)
    assert np.all(ppm2[:, 4:6, 0] < 0.05 * ppm2[:, 0:2, 0])
    assert np.allclose(ppm2[:, 6:, 1], ppm[:, 6:, 1] * (4.0 + 0.2 * x[6:]) / (14.0 + 0.2 * x[6:]))


# -- the seed's budget (exact = false) against the exact form ---------------------------------

def test_the_weight_table_is_the_exact_forms_quadrature_at_8_mm():
    """The table (tables/skin.py) against the 9 cells computed here from the profile's
    integral: the centre cell's mass inside R/3 by numerical integration, each ring tap the
    profile at its radius times pi R^2 / 9; normalised per channel and pattern."""
    from shadergen.tables.skin import TABLE_RADIUS_MM, sss_weight_table
    for patterns, poisson in ((1, False), (2, False), (4, True)):
        taps, w = sss_weight_table(patterns, poisson)
        assert taps.shape == (patterns, 8, 2) and w.shape == (patterns, 9, 3)
        assert np.allclose(taps, sx.sss_taps(patterns, poisson), atol=1e-7)
        rr = TABLE_RADIUS_MM
        r = np.linspace(0.0, rr / 3, 200001)
        core = np.trapezoid(2 * np.pi * r[:, None] * sx.profile(r), r, axis=0)
        ring = np.pi * rr * rr / 9 * sx.profile(np.hypot(taps[..., 0], taps[..., 1]) * rr)
        want = np.concatenate([np.broadcast_to(core, (patterns, 1, 3)), ring], 1)
        want = want / want.sum(1, keepdims=True)
        assert np.allclose(w, want, rtol=1e-5, atol=1e-9)
        assert np.allclose(w.sum(1), 1.0, atol=1e-6)


@pytest.mark.parametrize("backend", sorted(targets()))
def test_the_table_form_is_the_exact_form_where_they_agree(backend):
    """Constant depth (both footprints equal), an 8 mm kernel under max_radius: the 9-tap
    table with one linear tap of the premultiplied light gives the exact form's masked
    quadrature, up to the table's float32 rounding -- on the backend, both forms."""
    require_runner(targets()[backend].runner)
    h, w = 32, 48
    y, x = np.mgrid[0:h, 0:w]
    skin = (x - 24) ** 2 + (y - 16) ** 2 < 13 ** 2
    rgb = np.random.default_rng(5).uniform(0.1, 1.0, (h, w, 3))
    inp = _sss_inputs(rgb, skin)
    params = {"radius": 8.0, "world_per_mm": 0.05, "max_radius": 16.0}
    table = api.run_technique("skin_sss_screen", inp, params | {"exact": False},
                              backend=backend)["scattered"]
    exact = api.run_technique("skin_sss_screen", inp, params | {"exact": True},
                              backend=backend)["scattered"]
    assert np.max(np.abs(table - exact)) < 2e-6, backend
    # on a depth slope they part: the table form's footprint is the larger axis's
    inp["depth"] = inp["depth"].copy()
    inp["depth"][..., 0] += 0.05 * x
    table = api.run_technique("skin_sss_screen", inp, params | {"exact": False},
                              backend=backend)["scattered"]
    exact = api.run_technique("skin_sss_screen", inp, params | {"exact": True},
                              backend=backend)["scattered"]
    assert np.max(np.abs(table - exact)) > 1e-3


def test_the_table_form_is_the_seeds_budget():
    """exact = false computes no exp and takes one linear tap per ring offset; the exact form
    evaluates the profile (exp) per pixel and builds each tap from fetches."""
    from shadergen.render import technique_text
    cheap = technique_text(api._variant("skin_sss_screen", "glsl", {"exact": False}))
    full = technique_text(api._variant("skin_sss_screen", "glsl", {"exact": True}))
    cheap, full = "".join(cheap), "".join(full)
    assert "exp(" not in cheap and "skin_sss_tap" not in cheap
    assert cheap.count("sample_linear(masked") == 1 and "for (int i = 0; i < 8; i++)" in cheap
    assert "exp(" in full and "skin_sss_tap(light" in full and "sample_linear" not in full


def test_the_table_forms_radius_is_isotropic_and_squeezed():
    """The mip-level footprint: one pixel radius for both axes, from the larger footprint;
    close up the kernel is squeezed to max_radius pixels (the weights stay the table's)."""
    h, w = 8, 8
    x = np.arange(w, dtype=float)
    depth = np.zeros((h, w, 4))
    depth[..., 0] = 4.0 + 0.2 * x
    vals = {n: p.default for n, p in techniques()["skin_sss_screen"].params.items()}
    fx, fy = sx.footprint(depth, vals, h)
    assert np.all(fx > fy)
    rpx = sx.table_radius_px(depth, vals, h)
    assert np.allclose(rpx, np.minimum(vals["radius"] * vals["world_per_mm"] / fx,
                                       vals["max_radius"]))
    depth[..., 0] = 0.05                                   # close up: squeezed
    assert np.all(sx.table_radius_px(depth, vals, h) == vals["max_radius"])
