"""Every result-changing difference between GLSL, GLSL ES and OpenCL C, executed on each
backend through the target layer (docs/precision.md "Semantics handled once" lists them).

Each test writes a small body in the technique dialect, renders it exactly as a technique
would be (render_source: prelude, [rename], entry point, literal suffixes) and checks the
dialect's meaning on every target (shadergen.target.targets()). A target whose runtime
cannot start here is skipped. What only one target can show is tested in its folder (e.g.
GLSL's hardware derivatives: targets/glsl/test_target.py).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from shadergen.target import targets
from shadergen.testing import every_target, row, run_body as run

TARGETS = every_target()
NAN = float("nan")
# Bilinear weights: neither spec fixes their precision; D3D10+ hardware guarantees 8 bits of
# sub-texel precision and both measured backends are far better (docs/precision.md: llvmpipe
# exact, PoCL 2^-19). A wrong texel centre or flipped axis is off by a whole texel step.
WEIGHT_TOL = 2.0 ** -8


@pytest.fixture(params=TARGETS)
def target(request):
    return request.param


def test_mod_is_floored_not_truncated(target):
    v = row((-1, 3), (-3.5, 2), (5, -3), (-0.25, 1), (7, 7))
    r = run(target, "vec4 v = fetch(v_in, sg_pixel);\nsg_out_r = vec4(mod(v.x, v.y));",
            {"v_in": v})[0, :, 0]
    assert r.tolist() == [2.0, 0.5, -1.0, 0.75, 0.0]     # fmod would give -1, -1.5, 2, -0.25


def test_fract_is_x_minus_floor(target):
    # OpenCL's fract(x, &i) clamps below 1: fract(-1e-10) would be 0.99999994 there.
    v = row((-0.25,), (-1e-10,), (2.5,), (-0.0,), (3.0,))
    r = run(target, "sg_out_r = vec4(fract(fetch(v_in, sg_pixel).x));", {"v_in": v})[0, :, 0]
    assert r.tolist() == [0.75, 1.0, 0.5, 0.0, 0.0]


def test_split_hi_clears_the_low_12_significand_bits(target):
    """split_hi (Dekker's split, techniques/_lib/water_gerstner.j2): the high half keeps the
    top 12 of 24 significand bits, by bits; x - split_hi(x) is exact."""
    xs = np.array([1.3, -600.0, 7.3, 1e-20, 3.0e30], np.float32)
    v = row(*[(x,) for x in xs])
    r = run(target, "float x = fetch(v_in, sg_pixel).x;\n"
            "sg_out_r = vec4(split_hi(x), x - split_hi(x), 0.0, 0.0);", {"v_in": v})[0]
    want = (xs.view(np.int32) & np.int32(-4096)).view(np.float32)
    assert r[:, 0].tolist() == want.tolist()
    assert (r[:, 0].astype(np.float64) + r[:, 1]).tolist() == xs.astype(np.float64).tolist()


def test_atan2_takes_y_then_x(target):
    v = row((1, -1), (-1, -1), (1, 0), (0, -1), (-1, 1))
    r = run(target, "vec4 v = fetch(v_in, sg_pixel);\nsg_out_r = vec4(atan2(v.x, v.y));",
            {"v_in": v})[0, :, 0]
    want = [3 * math.pi / 4, -3 * math.pi / 4, math.pi / 2, math.pi, -math.pi / 4]
    # GLSL gives atan no precision; llvmpipe measured 3.3e-6 (docs/precision.md). Swapped
    # arguments would be off by at least pi/2.
    assert np.allclose(r, want, rtol=0, atol=1e-5)


def test_inversesqrt_maps_to_rsqrt(target):
    v = row((4.0,), (0.25,), (1e-6,))
    r = run(target, "sg_out_r = vec4(inversesqrt(fetch(v_in, sg_pixel).x));",
            {"v_in": v})[0, :, 0]
    want = np.array([0.5, 2.0, 1000.0])
    assert np.all(np.abs(r - want) <= 2 * np.spacing(want.astype(np.float32)))   # 2 ULP


def test_float_literals_never_become_double(target):
    # 16777217.0 is not a float: as a double literal (unsuffixed in OpenCL C) a * 16777217.0
    # - 16777216.0 is 1 for a = 1; in float arithmetic both constants are 2^24 and it is 0.
    r = run(target, "float a = fetch(v_in, sg_pixel).x;\n"
                    "sg_out_r = vec4(a * 16777217.0 - 16777216.0);", {"v_in": row((1.0,))})
    assert r[0, 0, 0] == 0.0


def test_vector_select_takes_b_where_the_condition_holds(target):
    a = row((1, 2, 3, 4), (1e8, -5, 0, 7))
    b = row((10, 20, 30, 40), (1, 6, -0.0, 8))
    x = row((0, 1, 0, 1), (0, 0, 1, 1))
    body = ("vec4 a = fetch(a_in, sg_pixel);\nvec4 b = fetch(b_in, sg_pixel);\n"
            "vec4 x = fetch(x_in, sg_pixel);\n"
            "sg_out_r = select(a, b, lessThan(x, vec4(0.5)));")
    r = run(target, body, {"a_in": a, "b_in": b, "x_in": x})[0]
    # exact, even with disparate magnitudes (mix(1e8, 1.0, 1.0) need not be 1: Mesa may lower
    # mix to x + (y - x) a, which gives 0 there; select is the dialect's conditional)
    assert r.tolist() == [[10, 2, 30, 4], [1, 6, 0, 7]]


def test_any_all_of_comparisons(target):
    x = row((0, 1, 2, 3), (5, 6, 7, 8), (0, 0, 0, 0))
    body = ("vec4 x = fetch(x_in, sg_pixel);\n"
            "float a = any(lessThan(x, vec4(1.0))) ? 1.0 : 0.0;\n"
            "float b = all(greaterThanEqual(x, vec4(0.0))) ? 1.0 : 0.0;\n"
            "float c = any(notEqual(x, vec4(0.0))) ? 1.0 : 0.0;\n"
            "float d = all(equal(x, vec4(0.0))) ? 1.0 : 0.0;\n"
            "sg_out_r = vec4(a, b, c, d);")
    r = run(target, body, {"x_in": x})[0]
    assert r.tolist() == [[1, 1, 1, 0], [0, 1, 1, 0], [1, 1, 0, 1]]


def test_integer_division_and_modulo_are_floored(target):
    pairs = [(a, b) for a in range(-9, 10) for b in (1, 2, 3, 4, 7)]
    v = row(*[(a, b) for a, b in pairs])
    body = ("vec4 v = fetch(v_in, sg_pixel);\nint a = int(v.x);\nint b = int(v.y);\n"
            "sg_out_r = vec4(float(idiv(a, b)), float(imod(a, b)), float(iabs(a)), "
            "float(iclamp(imin(a, b), -3, imax(b, 2))));")
    r = run(target, body, {"v_in": v})[0]
    a, b = np.array(pairs).T
    assert r[:, 0].tolist() == np.floor_divide(a, b).tolist()
    assert r[:, 1].tolist() == np.mod(a, b).tolist()
    assert r[:, 2].tolist() == np.abs(a).tolist()
    assert r[:, 3].tolist() == np.clip(np.minimum(a, b), -3, np.maximum(b, 2)).tolist()


def test_plain_int_operators_agree_on_non_negative_operands(target):
    # The dialect allows / and % only there (llvmpipe computes -7 % 2 = 1, C gives -1).
    pairs = [(a, b) for a in range(0, 12) for b in (1, 2, 5)]
    v = row(*pairs)
    r = run(target, "vec4 v = fetch(v_in, sg_pixel);\nint a = int(v.x);\nint b = int(v.y);\n"
                    "sg_out_r = vec4(float(a / b), float(a % b), 0.0, 0.0);", {"v_in": v})[0]
    a, b = np.array(pairs).T
    assert r[:, 0].tolist() == (a // b).tolist() and r[:, 1].tolist() == (a % b).tolist()


def test_min_max_clamp_ignore_nan(target):
    v = row((NAN, 1), (1, NAN), (NAN, NAN), (-2, 5))
    body = ("vec4 v = fetch(v_in, sg_pixel);\n"
            "sg_out_r = vec4(min(v.x, v.y), max(v.x, v.y), clamp(v.x, 0.0, 1.0), "
            "saturate(v.x));")
    r = run(target, body, {"v_in": v})[0]
    assert r[0].tolist() == [1, 1, 0, 0]
    assert r[1].tolist() == [1, 1, 1, 1]
    assert np.isnan(r[2, :2]).all() and r[2, 2:].tolist() == [0, 0]
    assert r[3].tolist() == [-2, 5, 0, 0]


def _texture(w, h):
    """Texel (x, y) holds (x, y, 10 x + y, 1): every texel distinct, value = position."""
    t = np.zeros((h, w, 4), np.float32)
    t[..., 0] = np.arange(w)[None, :]
    t[..., 1] = np.arange(h)[:, None]
    t[..., 2] = 10 * t[..., 0] + t[..., 1]
    t[..., 3] = 1
    return t


def test_fetch_clamps_to_edge_and_rows_are_y(target):
    tex = _texture(4, 3)
    q = row((-1, -1), (4, 1), (1, 5), (-7, 2), (2, 1), (3, 2))
    body = "vec4 q = fetch(q_in, sg_pixel);\nsg_out_r = fetch(tex, to_ivec2(q.xy));"
    r = run(target, body, {"q_in": q, "tex": tex}, size=(6, 1))[0]
    assert r[:, :2].tolist() == [[0, 0], [3, 1], [1, 2], [0, 2], [2, 1], [3, 2]]


def test_sample_linear_texel_centres_origin_and_orientation(target):
    tex = _texture(8, 4)
    body = "sg_out_r = sample_linear(lin, sg_uv) - fetch(lin, sg_pixel);"
    # same size as the output: sg_uv is a texel centre, so bilinear returns that texel
    r = run(target, body, {"lin": tex}, size=(8, 4), filters={"lin": "linear"})
    assert np.abs(r).max() <= WEIGHT_TOL * 10          # z changes by 10 per texel in x


def test_sample_linear_between_centres_and_clamped_at_edges(target):
    tex = _texture(8, 4)
    w, h = 8, 4
    uv = row(((3 + 1) / w, (1 + 0.5) / h),       # halfway between x = 3 and 4 on row 1
             ((2 + 0.5) / w, (2 + 0.75) / h),     # a quarter of the way from row 2 to 3
             (0.0, 0.0),                          # the corner: clamp to texel (0, 0)
             (-0.5, 1.5),                         # outside: clamp to edge
             (1.0, 1.0))
    body = "vec2 uv = fetch(q, sg_pixel).xy;\nsg_out_r = sample_linear(lin, uv);"
    r = run(target, body, {"q": uv, "lin": tex}, size=(5, 1), filters={"lin": "linear"})[0]
    want = [[3.5, 1], [2, 2.25], [0, 0], [0, 3], [7, 3]]
    assert np.abs(r[:, :2] - np.array(want)).max() <= WEIGHT_TOL


def test_texture_size_of_an_input_at_another_scale(target):
    r = run(target, "sg_out_r = vec4(to_vec2(texture_size(big)), 0.0, 0.0);",
            {"big": _texture(6, 10)}, size=(3, 5))
    assert r[0, 0, :2].tolist() == [6, 10]


def _quad_diff(t, axis):
    """The 2x2-quad fine difference along axis (1 = x, 0 = y), in float32 like the GPU."""
    hi = np.take(t, np.arange(t.shape[axis]) | 1, axis=axis)
    lo = np.take(t, np.arange(t.shape[axis]) & ~1, axis=axis)
    return (hi - lo).astype(np.float32)


def test_ddx_ddy_are_quad_differences_on_every_target(target):
    rng = np.random.default_rng(4)
    tex = rng.uniform(-1, 1, (6, 8, 4)).astype(np.float32)
    body = "sg_out_r = vec4(ddx(t, sg_pixel).xy, ddy(t, sg_pixel).xy);"
    r = run(target, body, {"t": tex})
    assert np.array_equal(r[..., :2], _quad_diff(tex, 1)[..., :2])
    assert np.array_equal(r[..., 2:], _quad_diff(tex, 0)[..., :2])


@pytest.mark.parametrize("name", [n for n in TARGETS if "comp" in targets()[n].stages])
def test_compute_entry_gives_the_fragment_result_and_derivatives(name):
    rng = np.random.default_rng(6)
    tex = rng.uniform(-1, 1, (9, 10, 4)).astype(np.float32)   # not a multiple of 8: guard
    body = ("vec4 v = fetch(t, sg_pixel);\n"
            "if (imod(sg_pixel.x + sg_pixel.y, 3) == 0) { SG_KILL; }\n"
            "sg_out_r = vec4(v.x * sg_uv.x, ddx(t, sg_pixel).y, ddy(t, sg_pixel).z, 1.0);")
    frag = run(name, body, {"t": tex})
    comp = run(name, body, {"t": tex}, stage="comp")
    assert np.array_equal(frag, comp)
    assert (frag[..., 3] == 0).sum() == sum((x + y) % 3 == 0 for y in range(9) for x in range(10))


def test_kill_leaves_the_cleared_output(target):
    body = ("if (imod(sg_pixel.x, 2) == 1) { SG_KILL; }\n"
            "sg_out_r = vec4(1.0, float(sg_pixel.x), float(sg_pixel.y), 1.0);")
    r = run(target, body, {"unused": np.zeros((3, 4, 4), np.float32)}, size=(4, 3))
    assert r[:, 1::2].tolist() == np.zeros((3, 2, 4)).tolist()
    assert r[:, 0::2, 1].tolist() == [[0, 2]] * 3 and r[:, 0, 2].tolist() == [0, 1, 2]


def test_conversions_truncate_toward_zero(target):
    v = row((2.7, -2.7, 3, -2))
    body = ("vec4 v = fetch(v_in, sg_pixel);\n"
            "ivec2 i = to_ivec2(v.xy);\n"
            "vec2 f = to_vec2(ivec2(int(v.z), int(v.w)));\n"
            "sg_out_r = vec4(float(i.x), float(i.y), f.x + 0.5, f.y);")
    r = run(target, body, {"v_in": v})[0, 0]
    assert r.tolist() == [2, -2, 3.5, -2]


def test_const_array_and_literal_spelling(target):
    t = targets()[target]
    arr = t.const_array("float", "table", [t.literal(x, "float") for x in (0.0, 0.26, 0.51, 0.76)])
    body = (arr + "\nvec3 c = " + t.literal([0.5, 1e-7, 3e20], "vec3") + ";\n"
            "sg_out_r = vec4(table[imod(sg_pixel.x, 4)], c);")
    r = run(target, body, {"unused": np.zeros((1, 6, 4), np.float32)}, size=(6, 1))[0]
    assert r[:, 0].tolist() == np.float32([0.0, 0.26, 0.51, 0.76, 0.0, 0.26]).tolist()
    assert r[0, 1:].tolist() == np.float32([0.5, 1e-7, 3e20]).tolist()


def test_every_comparison_and_vector_conversion(target):
    x = row((0, 1, 2, 3))
    body = ("vec4 x = fetch(x_in, sg_pixel);\n"
            "vec4 one = vec4(1.0);\n"
            "float le = all(lessThanEqual(x.xy, one.xy)) ? select(0.0, 1.0, x.x < 0.5) : 9.0;\n"
            "vec4 gt = select(vec4(0.0), vec4(1.0), greaterThan(x, one));\n"
            "vec3 f3 = to_vec3(ivec3(int(x.w), -1, 2));\n"
            "ivec4 i4 = to_ivec4(x * 1.5);\n"
            "ivec3 i3 = to_ivec3(-x.yzw * 0.75);\n"
            "vec4 f4 = to_vec4(ivec4(i3, 7));\n"
            "sg_out_r = vec4(le + gt.z + gt.w, f3.x + f3.y, float(i4.w) + f4.z, float(i4.y) + f4.w);")
    r = run(target, body, {"x_in": x})[0, 0]
    assert r.tolist() == [3, 2, 4 - 2, 1 + 7]              # to_ivec3(-2.25) = -2: toward zero


def test_length_and_normalize_share_glsl_formulas_edge_results(target):
    v = row((0, 0, 0), (1e20, 1e20, 0), (3, 4, 12))
    body = ("vec3 v = fetch(v_in, sg_pixel).xyz;\n"
            "sg_out_r = vec4(normalize(v).x, length(v), distance(v, vec3(0.0)), 0.0);")
    r = run(target, body, {"v_in": v})[0]
    assert np.isnan(r[0, 0]) and r[0, 1] == 0          # normalize(0) is NaN everywhere
    assert np.isinf(r[1, 1]) and np.isinf(r[1, 2])      # sqrt(dot) overflows everywhere
    assert r[2, 1] == 13 and abs(r[2, 0] - 3 / 13) <= 4 * np.spacing(np.float32(3 / 13))
