"""Hair techniques (catalogue section 6, seed slides 73-77): the example scene on every
backend, and behaviour that can fail -- Kajiya-Kay peaks where T.H = 0 with the value the
formula gives, is symmetric in the tangent's sign except for smoothstep's attenuation, its
shift moves the peak to (T + sN).H = 0; the three direction sources agree; Ward with
alpha_x = alpha_y is the isotropic lobe whatever the tangent; the camera light of the second
pass adds exactly Ward's L = V term, largest where the normal faces the eye; the smart blur
turns a 2x2 hair dither into its mean, keeps what is in front of the hair out of it and
leaves the frame away from hair untouched."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen.testing import EXAMPLES, require_runner
from shadergen import api

BACKENDS = ["glsl", "glsl_es", "opencl"]
W, H = 181, 2                      # one angle per pixel column, two rows (not square)
ANG = np.linspace(-np.pi, np.pi, W)


def test_the_example_scene_validates_on_every_backend():
    for b in BACKENDS:
        require_runner(b)
    report = api.validate_file(EXAMPLES / "hair.sg")
    assert report.ok, report.failures
    assert sorted({c.technique for c in report.cases}) == [
        "hair_kajiya_kay", "hair_smart_blur", "hair_ward", "hair_ward_pass", "screen_door"]
    assert report.ran == 3 * 6


def _flat(tangent_xyz, shift=0.0, normal=(0.0, 0.0, 1.0)):
    """Normal n everywhere (hair mask 1), position 0, the given tangents (H, W, 3)."""
    n = np.broadcast_to(np.array([*normal, 1.0]), (H, W, 4))
    t = np.concatenate([tangent_xyz, np.full((H, W, 1), shift)], -1)
    return {"normal": n, "position": np.zeros((H, W, 3)), "tangent": t,
            "direction_map": np.full((H, W, 3), 0.5), "spec_mask": np.ones((H, W, 1))}


def _tangents(ang):
    """Unit tangents in the plane z = 0 (perpendicular to N = z) at angle `ang` from x."""
    a = np.broadcast_to(ang, (H, W))
    return np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], -1)


# V = z, L = x: H = (1, 0, 1)/sqrt 2, so T.H = cos(ang) / sqrt 2 for the tangents above.
KK = {"camera_pos": [0.0, 0.0, 10.0], "light_pos": [10.0, 0.0, 0.0], "shift1": 0.0,
      "shift2": 0.0, "exponent1": 64.0, "color1": [1.0, 1.0, 1.0], "color2": [0.0, 0.0, 0.0],
      "intensity": 1.0, "light_color": [1.0, 1.0, 1.0], "sparkle": 0.0}


def _kk(backend, inputs, **params):
    return api.run_technique("hair_kajiya_kay", inputs, KK | params, backend)["specular"][0, :, 0]


def _t_dot_h(inputs):
    """T.H with T the tangent as the technique reads it (stored float16, then unit)."""
    t = api.prepare_inputs("hair_kajiya_kay", inputs)[0]["tangent"][0, :, :3].astype(float)
    t[:, 2] = 0.0                                  # perpendicular to N = z (Gram-Schmidt)
    t /= np.linalg.norm(t, axis=-1, keepdims=True)
    return t @ (np.array([1.0, 0.0, 1.0]) / np.sqrt(2.0))


def _smoothstep(e0, e1, x):
    t = np.clip((x - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3 - 2 * t)


@pytest.mark.parametrize("backend", BACKENDS)
def test_kajiya_kay_peaks_where_t_dot_h_is_zero_and_follows_the_formula(backend):
    require_runner(backend)
    inputs = _flat(_tangents(ANG))
    out = _kk(backend, inputs)
    c = _t_dot_h(inputs)
    # The formula itself: smoothstep(-1, 0, T.H) sin(T, H)^64 (dc amplified by <= 0.61 x 8).
    np.testing.assert_allclose(out, _smoothstep(-1, 0, c) * (1 - c * c) ** 32, atol=1e-5)
    # Maximal (= colour x intensity x light = 1) exactly where T is perpendicular to H.
    peaks = np.flatnonzero(out > out.max() - 1e-6)
    assert set(np.round(np.degrees(ANG[peaks]))) <= {-90.0, 90.0}, ANG[peaks]
    assert abs(out.max() - 1.0) < 1e-5


@pytest.mark.parametrize("backend", BACKENDS)
def test_kajiya_kay_tangent_sign_only_changes_the_smoothstep_factor(backend):
    require_runner(backend)
    ang = np.linspace(-1.4, 1.4, W)        # T.H = cos(ang)/sqrt 2 > 0
    plus = _kk(backend, _flat(_tangents(ang)))
    minus = _kk(backend, _flat(-_tangents(ang)))
    c = _t_dot_h(_flat(_tangents(ang)))          # float16 rounds -T and T alike
    # sin(T, H) is the same for -T; smoothstep(-1, 0, -c) < 1 attenuates the flipped side.
    np.testing.assert_allclose(minus, _smoothstep(-1, 0, -c) * plus, atol=2e-6)
    side = (c > 0.3) & (plus > 1e-4)                # smoothstep(-1, 0, -0.3) = 0.78
    assert side.sum() > 20 and np.all(minus[side] < 0.8 * plus[side])


@pytest.mark.parametrize("backend", BACKENDS)
def test_kajiya_kay_shift_moves_the_peak_to_the_shifted_tangent(backend):
    require_runner(backend)
    ang = np.linspace(0.0, np.pi, W)
    # shift s: (T + s N).H = 0 <=> cos(ang) = -s; the per-strand shift (tangent.w) adds.
    by_param = _kk(backend, _flat(_tangents(ang)), shift1=0.25)
    by_texture = _kk(backend, _flat(_tangents(ang), shift=0.25))
    np.testing.assert_allclose(by_texture, by_param, atol=1e-6)
    peak = ang[np.argmax(by_param)]
    assert abs(np.cos(peak) + 0.25) < 0.02, np.cos(peak)
    unshifted = ang[np.argmax(_kk(backend, _flat(_tangents(ang))))]
    assert abs(np.cos(unshifted)) < 0.02


@pytest.mark.parametrize("technique", ["hair_kajiya_kay", "hair_ward"])
@pytest.mark.parametrize("backend", BACKENDS)
def test_direction_map_and_uv_rotation_turn_the_tangent_alike(backend, technique):
    require_runner(backend)
    base = _flat(_tangents(np.linspace(-1.0, 1.0, W)))
    if technique == "hair_ward":
        del base["spec_mask"]
    params = {"camera_pos": [0.3, -0.2, 10.0], "light_pos": [10.0, 2.0, 3.0]}
    out = "specular"
    # An 8-bit direction map: the angle it encodes is what the UV rotation is given.
    rg = np.array([200, 220]) / 255.0
    angle = np.degrees(np.arctan2(2 * rg[1] - 1, 2 * rg[0] - 1))
    mapped = dict(base, direction_map=np.broadcast_to([*rg, 0.0], (H, W, 3)))
    a = api.run_technique(technique, mapped, params | {"direction": 1}, backend)[out]
    b = api.run_technique(technique, base, params | {"direction": 2, "uv_rotation": angle},
                          backend)[out]
    # float32 rounding of the rotation, amplified by the lobes (<= 0.61 sqrt(e) for
    # Kajiya-Kay, tolerance reasons in the technique.toml files)
    np.testing.assert_allclose(a, b, atol=1e-5)
    # Rotating by 90 deg is the geometry tangent N x T; and the rotation does change things.
    turned = dict(base, tangent=np.concatenate(
        [np.cross([0.0, 0.0, 1.0], base["tangent"][..., :3]), base["tangent"][..., 3:]], -1))
    c = api.run_technique(technique, base, params | {"direction": 2, "uv_rotation": 90.0},
                          backend)[out]
    d = api.run_technique(technique, turned, params | {"direction": 0}, backend)[out]
    np.testing.assert_allclose(c, d, atol=1e-5)
    assert np.max(np.abs(c - b)) > 1e-2


def _ward_inputs(tangent_ang):
    """Normals tilted across the row (so H.N varies), the given tangent angle about each."""
    tilt = np.broadcast_to(np.linspace(-0.6, 0.6, W), (H, W))
    n = np.stack([np.sin(tilt), np.zeros_like(tilt), np.cos(tilt)], -1)
    b = np.broadcast_to([0.0, 1.0, 0.0], n.shape)
    t0 = np.cross(b, n)                                  # perpendicular to n, in the xz plane
    t = np.cos(tangent_ang) * t0 + np.sin(tangent_ang) * b
    inp = _flat(t)
    del inp["spec_mask"]
    inp["normal"] = np.concatenate([n, np.ones((H, W, 1))], -1)
    # the normals as the techniques read them (stored float16), made unit
    nq = api.prepare_inputs("hair_ward", inp)[0]["normal"][..., :3].astype(float)
    return inp, nq / np.linalg.norm(nq, axis=-1, keepdims=True)


WARD = {"camera_pos": [0.0, 0.0, 10.0], "light_pos": [4.0, 0.0, 9.0], "rho_s": 0.25,
        "light_color": [1.0, 1.0, 1.0]}


@pytest.mark.parametrize("backend", BACKENDS)
def test_ward_with_equal_alphas_is_isotropic(backend):
    require_runner(backend)
    runs = {}
    for ang in (0.0, 0.7, 1.9):
        inp, n = _ward_inputs(ang)
        for ax, ay in ((0.2, 0.2), (0.1, 0.4)):
            runs[ang, ax] = api.run_technique("hair_ward", inp, WARD | {
                "alpha_x": ax, "alpha_y": ay}, backend)["specular"][0, :, 0]
    # Equal alphas: the tangent does not matter, and it is Ward's isotropic lobe
    # rho_s exp(-tan^2 d / a^2) / (4 pi a^2) sqrt(cos i / cos r).
    for ang in (0.7, 1.9):
        np.testing.assert_allclose(runs[ang, 0.2], runs[0.0, 0.2], rtol=1e-5, atol=1e-7)
    v = np.array([0.0, 0.0, 1.0])
    l = np.array([4.0, 0.0, 9.0]) / np.linalg.norm([4.0, 0.0, 9.0])
    h = (v + l) / np.linalg.norm(v + l)
    ci, cr, ch = n[0] @ l, n[0] @ v, n[0] @ h
    iso = 0.25 * np.exp(-(1 / ch ** 2 - 1) / 0.04) / (4 * np.pi * 0.04) * np.sqrt(ci / cr)
    np.testing.assert_allclose(runs[0.0, 0.2], iso, rtol=1e-4, atol=1e-7)
    # Control: unequal alphas do depend on the tangent.
    assert np.max(np.abs(runs[0.7, 0.1] - runs[0.0, 0.1])) > 1e-2


@pytest.mark.parametrize("backend", BACKENDS)
def test_the_camera_light_adds_ward_with_l_equal_v_largest_facing_the_eye(backend):
    require_runner(backend)
    inp, n = _ward_inputs(0.0)
    back = np.broadcast_to([0.1, 0.2, 0.3, 5.0], (H, W, 4)).copy()
    inp = {k: inp[k] for k in ("normal", "position", "tangent")} | {"back_buffer": back}
    inp["normal"] = inp["normal"].copy()
    inp["normal"][1, :, 3] = 0.0                      # row 1: not hair
    dark = {"light1_color": [0.0] * 3, "light2_color": [0.0] * 3, "rho_s": 0.2,
            "alpha_x": 0.15, "alpha_y": 0.5, "camera_pos": [0.0, 0.0, 10.0]}
    off = api.run_technique("hair_ward_pass", inp, dark | {"camera_light": [0.0] * 3},
                            backend)["color"]
    on = api.run_technique("hair_ward_pass", inp, dark | {"camera_light": [0.5] * 3},
                           backend)["color"]
    bb = api.prepare_inputs("hair_ward_pass", inp)[0]["back_buffer"]
    np.testing.assert_array_equal(off[..., :3], bb[..., :3])   # no light: the back buffer
    np.testing.assert_array_equal(on[1, :, :3], bb[1, :, :3])  # not hair: untouched
    added = (on - off)[0, :, 0]
    # L = V = z: exponent -((V.X/ax)^2 + (V.Y/ay)^2)/(V.N)^2 with X in the xz plane, V.Y = 0.
    vn = n[0, :, 2]                                  # V.N; V.X^2 = 1 - V.N^2 (V.Y = 0)
    expect = 0.2 * 0.5 * np.exp(-(1 - vn ** 2) / (0.15 * vn) ** 2) / (4 * np.pi * 0.15 * 0.5)
    np.testing.assert_allclose(added, expect, rtol=1e-4, atol=1e-7)
    # Largest where the normal faces the eye (tilt 0, the middle column): H = N, exp = 1.
    assert np.argmax(added) == W // 2
    assert abs(added[W // 2] - 0.2 * 0.5 / (4 * np.pi * 0.15 * 0.5)) < 1e-6


@pytest.mark.parametrize("backend", BACKENDS)
def test_smart_blur_blends_the_dither_and_keeps_what_is_in_front_sharp(backend):
    require_runner(backend)
    w, h = 48, 24
    x, y = np.meshgrid(np.arange(w), np.arange(h))
    hair_a, behind_b, front_c, wall_d = [0.8, 0.5, 0.2], [0.2, 0.3, 0.6], [0.1, 0.9, 0.1], \
        [0.5, 0.5, 0.5]
    region = x < 30                                     # hair over skin 2 cm behind it
    hair = region & ((x + y) % 2 == 0)                  # the 50 % screen-door pattern
    front = region & (x >= 20) & (y >= 12)              # an object 1 m in front (t = 5 cm)
    hair &= ~front
    colour = np.where(hair[..., None], hair_a, behind_b)
    colour = np.where(front[..., None], front_c, colour)
    wall = np.where(((x // 2 + y) % 2 == 0)[..., None], wall_d, behind_b)  # detail a blur would lose
    colour = np.where(region[..., None], colour, wall)
    wall_edge = ~region & (x >= 34)                     # a depth step away from any hair
    depth = np.where(hair, 5.0, 5.02)
    depth = np.where(front, 4.0, depth)
    depth = np.where(~region, np.where(x >= 40, 9.0, 7.0), depth)
    inputs = {"color": colour, "depth": np.stack([depth, hair.astype(float),
                                                  np.zeros_like(depth)], -1)}
    def run(front_colour):
        c = np.where(front[..., None], front_colour, colour)
        return api.run_technique("hair_smart_blur", dict(inputs, color=c),
                                 {"depth_threshold": 0.05}, backend)["color"][..., :3]
    out = run(front_c)
    src = api.prepare_inputs("hair_smart_blur", inputs)[0]["color"][..., :3]
    # Inside the dithered hair (3x3 all hair/skin), every pixel is the 50:50 mean.
    inner = np.zeros_like(region)
    inner[1:-1, 1:19] = True
    mean = 0.5 * (src[hair & inner][0] + src[~hair & inner & ~front][0])
    np.testing.assert_allclose(out[inner], np.broadcast_to(mean, out[inner].shape), atol=1e-6)
    # The object in front keeps its colour, and the hair and skin next to it take nothing
    # from it: recolouring it changes no pixel outside it.
    np.testing.assert_allclose(out[front], src[front], atol=1e-6)
    other = run([0.9, 0.0, 0.9])
    touching = region & ~front & (x >= 19) & (y >= 11)
    assert touching.sum() > 10
    np.testing.assert_array_equal(other[~front], out[~front])
    # Control: where the object is only 2 cm in front (< t), it does blend in.
    depth2 = np.where(front, 4.98, depth)
    inputs = dict(inputs, depth=np.stack([depth2, hair.astype(float), np.zeros_like(depth)], -1))
    assert np.max(np.abs(run([0.9, 0.0, 0.9])[touching] - run(front_c)[touching])) > 0.05
    # Away from hair the frame is untouched, even across its own depth step.
    np.testing.assert_array_equal(out[wall_edge], src[wall_edge])
