"""Skin beyond the oily two-lobe layer (catalogue section 5, seed slides 49-72): behaviour that
can fail -- KSK and Cook-Torrance against their closed forms (written here with acos/tan, as
the sources do) and zero where they must be; the SSS profile's normalisation, the mask keeping
light from outside the skin out, the kernel following the depth; the texture-space blur acting
along its axis by the stretch map; translucency falling with thickness and measuring the way
through the object from the shadow map.
Validation on every target is covered by tests/test_catalogue.py and the example scene here."""
from __future__ import annotations

import math

import numpy as np
import pytest

from shadergen.testing import EXAMPLES, require_runner
from shadergen import api
from shadergen.catalog import techniques
from shadergen.tables.skin import SKIN_PROFILE
from shadergen.reference import skin_extra as sx

BACKENDS = ["glsl", "opencl"]
TECHNIQUES = ["skin_ksk_specular", "skin_cook_torrance", "skin_sss_screen",
              "skin_sss_texture_blur", "skin_translucency_thickness", "skin_translucency_shadow"]


def _runners():
    for b in BACKENDS:
        require_runner(b)


def test_the_example_scene_validates_on_every_target():
    for b in ("glsl", "glsl_es", "opencl"):
        require_runner(b)
    report = api.validate_file(EXAMPLES / "skin_extra.sg")
    assert report.ok, report.failures
    assert sorted({c.technique for c in report.cases}) == sorted(TECHNIQUES)
    assert all(b.status == "ok" for c in report.cases for b in c.backends)


# -- specular: closed forms -------------------------------------------------------------------

def _fan(n=64, span=170.0):
    """One row of pixels at the origin, normals swept through `span` degrees in the x-z plane
    (about the view direction +z), so N.L runs through positive and negative values."""
    a = np.radians(np.linspace(-span / 2, span / 2, n))
    normal = np.stack([np.sin(a), 0.3 * np.ones_like(a), np.cos(a)], -1)
    normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
    return normal[None], np.zeros((1, n, 3))


def _gems_ksk(N, L, V, rho_s, m, f0=0.028):
    """GPU Gems 3 listing 14-2 literally: alpha = acos(N.H), tan, pow."""
    ndotl = float(N @ L)
    if ndotl <= 0:
        return 0.0
    h = L + V
    H = h / np.linalg.norm(h)
    ndoth = float(N @ H)
    ta = math.tan(math.acos(ndoth))
    ph = math.exp(-ta * ta / (m * m)) / (m * m * ndoth ** 4)
    base = 1.0 - float(V @ H)
    f = base ** 5 + f0 * (1.0 - base ** 5)
    return ndotl * rho_s * max(ph * f / float(h @ h), 0.0)


def _cook_torrance(N, L, V, rho_s, m, f0=0.028):
    """Cook & Torrance 1982: R = F D G / (pi N.L N.V), D = exp(-(tan a / m)^2) / (m^2 cos^4 a)."""
    nl, nv = float(N @ L), float(N @ V)
    if nl <= 0 or nv <= 0:
        return 0.0
    H = (L + V) / np.linalg.norm(L + V)
    nh, vh = float(N @ H), float(V @ H)
    a = math.acos(nh)
    d = math.exp(-(math.tan(a) / m) ** 2) / (m * m * math.cos(a) ** 4)
    g = min(1.0, 2 * nh * nv / vh, 2 * nh * nl / vh)
    f = f0 + (1 - f0) * (1 - vh) ** 5
    return rho_s * f * d * g / (math.pi * nl * nv) * nl


@pytest.mark.parametrize("technique,closed_form", [("skin_ksk_specular", _gems_ksk),
                                                   ("skin_cook_torrance", _cook_torrance)])
@pytest.mark.parametrize("m", [0.15, 0.3, 0.6])
def test_specular_matches_the_closed_form_and_is_zero_facing_away(technique, closed_form, m):
    _runners()
    normal, position = _fan()
    light_pos, camera = np.array([3.0, 1.0, 2.0]), np.array([0.0, 0.0, 5.0])
    L, V = light_pos / np.linalg.norm(light_pos), camera / np.linalg.norm(camera)
    params = {"use_map": False, "rho_s": 0.2, "roughness": m, "light_color": [1.0, 1.0, 1.0],
              "light_pos": light_pos.tolist(), "camera_pos": camera.tolist()}
    want = np.array([closed_form(n, L, V, 0.2, m) for n in normal[0]])
    facing_away = normal[0] @ L <= 0
    assert facing_away.sum() >= 8 and (~facing_away).sum() >= 8     # both cases are exercised
    assert want.max() > 1e-3
    inputs = {"normal": normal, "position": position, "region_map": np.zeros((1, 64, 3))}
    for b in BACKENDS:
        got = api.run_technique(technique, inputs, params, backend=b)["specular"][0]
        assert np.allclose(got[:, 0], want, rtol=2e-4, atol=1e-7), b      # float32 vs float64
        assert np.all(got[facing_away, :3] == 0.0), b


def test_ksk_and_cook_torrance_are_different_models_and_read_the_region_map():
    _runners()
    inputs = api.default_inputs("skin_ksk_specular", (48, 32))
    ksk = api.run_technique("skin_ksk_specular", inputs, backend="opencl")["specular"]
    ct = api.run_technique("skin_cook_torrance", inputs, backend="opencl")["specular"]
    flat = api.run_technique("skin_ksk_specular", inputs, {"use_map": False},
                             backend="opencl")["specular"]
    assert np.max(np.abs(ksk - ct)) > 1e-3 and np.max(np.abs(ksk - flat)) > 1e-3


# -- subsurface scattering --------------------------------------------------------------------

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
    """A light buffer with the skin bit set where `skin`, a constant-depth buffer."""
    h, w = skin.shape
    code = (np.full((h, w), 100) & ~1) | skin.astype(int)
    light = np.concatenate([light_rgb, (code / 255.0)[..., None]], -1)
    d = np.zeros((h, w, 4))
    d[..., 0] = depth
    return {"light": light, "depth": d}


def test_sss_keeps_light_from_outside_the_skin_out():
    """Change every non-skin texel to something else: no skin pixel may change, yet taps of
    skin pixels do land on non-skin texels (so the mask has work to do)."""
    _runners()
    h, w = 32, 48
    y, x = np.mgrid[0:h, 0:w]
    skin = (x - 20) ** 2 + (y - 16) ** 2 < 12 ** 2
    rng = np.random.default_rng(3)
    rgb = rng.uniform(0.2, 1.0, (h, w, 3))
    other = np.where(skin[..., None], rgb, 40.0)
    params = {"radius": 8.0, "world_per_mm": 0.05, "max_radius": 16.0}
    a = _sss_inputs(rgb, skin)
    b = _sss_inputs(other, skin)
    for be in BACKENDS:
        oa = api.run_technique("skin_sss_screen", a, params, backend=be)["scattered"]
        ob = api.run_technique("skin_sss_screen", b, params, backend=be)["scattered"]
        assert np.max(np.abs(oa - ob)[skin]) < 1e-6, be
        assert np.allclose(ob[~skin][:, :3], other[~skin], rtol=1e-3)   # passes through (half)
    # without the mask the far-away 40s would be pulled in: the reference with every bit set
    unmasked = _sss_inputs(other, np.ones_like(skin))
    ref = api.run_reference("skin_sss_screen", unmasked, params)["scattered"]
    assert np.max(ref[skin][:, :3]) > 2.0


def test_sss_weights_are_normalised_a_constant_light_stays_constant():
    _runners()
    h, w = 24, 40
    skin = np.ones((h, w), bool)
    skin[:, 30:] = False
    rgb = np.broadcast_to([0.5, 0.25, 0.75], (h, w, 3)).copy()
    for be in BACKENDS:
        out = api.run_technique("skin_sss_screen", _sss_inputs(rgb, skin), backend=be)["scattered"]
        assert np.allclose(out[..., :3], rgb, atol=2e-6), be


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


def test_sss_red_scatters_further_and_the_kernel_shrinks_with_distance():
    """An impulse of light on skin: red spreads out of the texel, blue (0.0064 mm^2 and
    0.0484 mm^2 Gaussians) stays; twice as far away (depth 8 instead of 4) the red response
    lies half as many pixels out."""
    _runners()
    h, w = 48, 48
    skin = np.ones((h, w), bool)
    rgb = np.full((h, w, 3), 0.125)                # exact in the float16 light buffer
    rgb[h // 2, w // 2] = 1.0
    params = {"radius": 8.0, "world_per_mm": 0.05, "max_radius": 64.0, "patterns": 1}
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


# -- backside translucency --------------------------------------------------------------------

def test_quick_translucency_falls_with_thickness_by_beer_lambert():
    _runners()
    n = 32
    t = np.linspace(0.0, 1.5, n)
    normal = np.tile([0.0, 0.0, 1.0], (1, n, 1))
    position = np.zeros((1, n, 3))
    thickness = np.zeros((1, n, 4))
    thickness[0, :, 0], thickness[0, :, 3] = t, 1.0
    params = {"light_count": 1, "light1_pos": [0.0, 0.0, -4.0], "light1_color": [1.0, 1.0, 1.0],
              "sigma": [1.0, 2.5, 4.0], "tint": [1.0, 1.0, 1.0]}
    inputs = {"normal": normal, "position": position, "thickness": thickness}
    tq = inputs["thickness"][0, :, 0].astype(np.float16).astype(np.float64)   # float16 map
    for b in BACKENDS:
        out = api.run_technique("skin_translucency_thickness", inputs, params, backend=b)
        o = out["translucency"][0, :, :3]
        assert np.all(np.diff(o, axis=0) < 0), b                     # strictly decreasing
        assert np.allclose(o, np.exp(-np.outer(tq, [1.0, 2.5, 4.0])), rtol=1e-5), b
        assert np.all(o[-1, 0] > o[-1, 1]) and o[-1, 1] > o[-1, 2]     # red gets through best
    # a light in front (N.L > 0) gives nothing: translucency is light from behind
    front = api.run_technique("skin_translucency_thickness", inputs,
                              params | {"light1_pos": [0.0, 0.0, 4.0]}, backend="opencl")
    assert np.all(front["translucency"][0, :, :3] == 0.0)


def test_quick_translucency_sums_the_n_strongest_lights():
    _runners()
    inputs = api.default_inputs("skin_translucency_thickness", (48, 32))
    outs = [api.run_technique("skin_translucency_thickness", inputs, {"light_count": k},
                              backend="opencl")["translucency"][..., :3] for k in (1, 2, 3)]
    assert np.all(outs[1] >= outs[0] - 1e-7) and np.all(outs[2] >= outs[1] - 1e-7)
    assert np.max(outs[1] - outs[0]) > 1e-2 and np.max(outs[2] - outs[1]) > 1e-2


def _chord_exit(light, p):
    """Length of the light ray inside the unit sphere when p is its exit point."""
    d = (p - light) / np.linalg.norm(p - light, axis=-1, keepdims=True)
    b = np.sum(d * light, -1)
    disc = b * b - (light @ light - 1.0)
    return 2.0 * np.sqrt(np.maximum(disc, 0.0))


def test_accurate_translucency_measures_the_way_through_the_object():
    """On the skin sphere's far side (from the light), the thickness the shaders recover from
    their output, -ln(out / (light max(-N.L, 0))) / sigma, is the chord of the light ray
    through the sphere, to the shadow map's resolution."""
    _runners()
    size = (128, 128)
    inputs = api.default_inputs("skin_translucency_shadow", size)
    params = {"sigma": [1.0, 1.0, 1.0], "tint": [1.0, 1.0, 1.0], "light_color": [1.0, 1.0, 1.0]}
    out = api.run_technique("skin_translucency_shadow", inputs, params,
                            backend="opencl")["translucency"][..., 0]
    n = inputs["normal"][..., :3].astype(np.float64)
    p = inputs["position"][..., :3].astype(np.float64)
    light = np.array([2.0, 3.0, 4.0])
    lv = (light - p) / np.linalg.norm(light - p, axis=-1, keepdims=True)
    back = -np.sum(n * lv, -1)
    skin = inputs["object_id"][..., 2] > 0.5
    chord = _chord_exit(light, p)
    use = skin & (back > 0.3) & (chord > 0.2)
    assert use.sum() > 100
    t = -np.log(out[use] / back[use])
    err = np.abs(t - chord[use])         # a map texel spans ~3.5 cm at the sphere
    assert np.median(err) < 0.01 and np.mean(err < 0.05) > 0.9
    assert np.all(out[~skin] == 0.0)


@pytest.mark.parametrize("size", [(48, 32), (96, 64), (128, 128), (256, 256)])
def test_shadow_translucency_sensitivity_stays_inside_its_tolerance(size):
    """What the tolerance's reason relies on: the output's change per texel of map uv times
    the uv error (2.6e-7) times the map width is below max_abs on the validation inputs."""
    t = techniques()["skin_translucency_shadow"]
    vals = {n: p.default for n, p in t.params.items()}
    inputs = api.default_inputs("skin_translucency_shadow", size)
    width = inputs["shadow_map"].shape[1]
    assert sx.shadow_sensitivity(inputs, vals) * width * 2.6e-7 <= t.tolerance.max_abs


# -- texture-space diffusion ------------------------------------------------------------------

def test_the_blur_curve_is_gpu_gems_listing_14_5s_renormalised():
    from shadergen.tables.skin import gauss_bins
    c = gauss_bins()
    assert np.allclose(np.round(np.array(c) * 0.99953, 3), [0.006, 0.061, 0.242, 0.383, 0.242, 0.061, 0.006])
    assert math.isclose(sum(c), 1.0, abs_tol=1e-12) and c == c[::-1]


def _tsd_inputs(irr, stretch_u=0.5, stretch_v=0.5):
    h, w = irr.shape[:2]
    st = np.zeros((h, w, 4))
    st[..., 0], st[..., 1] = stretch_u, stretch_v
    return {"irradiance": irr, "stretch": st}


def test_texture_blur_acts_along_its_axis_only_and_widens_with_stretch():
    """A horizontal crease (a row) is untouched by the u pass and spread by the v pass; a
    larger stretch (texture units per metre, e.g. near a pole) spreads over more texels."""
    _runners()
    h, w = 32, 40
    irr = np.full((h, w, 3), 0.75)
    irr[16] = 0.25
    params = {"variance": 4.0, "world_per_mm": 0.05}          # sigma = 2 mm = 0.1 m
    inp = _tsd_inputs(irr)
    for b in BACKENDS:
        u = api.run_technique("skin_sss_texture_blur", inp, params | {"vertical": False}, backend=b)
        v = api.run_technique("skin_sss_texture_blur", inp, params | {"vertical": True}, backend=b)
        assert np.allclose(u["blurred"][..., :3], irr, atol=1e-6), b
        col = v["blurred"][:, 20, 0]
        assert col[16] > 0.3 and col[14] < 0.75 - 1e-3 and np.allclose(col[:8], 0.75, atol=1e-6)
        assert math.isclose(float(np.sum(0.75 - col)), 0.5, rel_tol=1e-3)     # energy kept
    wide = api.run_technique("skin_sss_texture_blur", _tsd_inputs(irr, stretch_v=1.0),
                             params | {"vertical": True}, backend="opencl")["blurred"][:, 20, 0]
    spread = lambda c: float(np.sum((0.75 - c) * (np.arange(h) - 16) ** 2) / np.sum(0.75 - c))
    assert 3.0 < spread(wide) / spread(col) < 5.0                    # twice the sigma in texels
