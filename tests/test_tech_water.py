"""Water techniques (catalogue section 7, seed slides 78-111): behaviour that can fail --
Gerstner waves with steepness <= 1 never loop (x displacement monotonic along x), the normal
is perpendicular to the surface's finite differences, the waves fade out on the shore, and an
RGBM8 round trip through the generated encode pass, an 8-bit store and the generated decode
pass errs by at most half a quantization step; the light from below the surface decays
with the ray length per channel, red first, and tends to the scattered colour; caustics light
only the bottom under water, attenuated by extinction; swamp water is a solid colour lit by
the blurred sun-shadow mask. Validation of every technique on every target
is tests/test_catalogue.py's."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen.testing import EXAMPLES, require_runner
from shadergen import api
from shadergen.catalog import techniques
from shadergen.inputs import quantize
from shadergen.reference import water as ref

BACKENDS = ["glsl", "opencl"]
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


@pytest.mark.parametrize("backend", BACKENDS)
def test_steepness_up_to_one_never_loops(backend):
    require_runner(backend)
    for q in (0.5, 1.0):
        p, n = _gerstner(backend, _row(), steepness=q, **ALONG_X)
        assert _monotonic(p[..., 0]), q
        assert n[..., 2].min() > 0.0, q                  # the surface never faces down
    # the check has teeth: past the declared range (which the api refuses) the same waves
    # loop, shown with the float64 formulas
    g = _row()
    p, _, _ = ref.gerstner(g[..., :2], g[..., 2], DEFAULTS | ALONG_X | {"steepness": 3.0})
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


@pytest.mark.parametrize("backend", BACKENDS)
def test_normal_is_perpendicular_to_the_surface(backend):
    require_runner(backend)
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


@pytest.mark.parametrize("backend", BACKENDS)
def test_waves_fade_out_on_the_shore(backend):
    require_runner(backend)
    x = np.linspace(-5.0, 5.0, 64)[None, :].repeat(8, 0)
    y = np.linspace(-1.0, 1.0, 8)[:, None].repeat(64, 1)
    depth = np.where(x < 0.0, 10.0, -0.5)                # land on the right
    p, n = _gerstner(backend, _grid(x, y, depth))
    land = x > 0.0
    assert np.array_equal(p[land][:, :3], _grid(x, y, 0.0)[land][:, :3].astype(np.float32))
    assert np.all(n[land][:, :3] == [0.0, 0.0, 1.0])
    assert np.all(p[land][:, 3] == 0.0) and np.all(p[~land][:, 3] == 1.0)
    assert np.abs(p[~land][:, 2]).max() > 0.2            # open water moves


def test_rgbm_quantization_bound_in_the_reference():
    """decode(round8(encode(x))) errs by <= R M / 510 per channel; never clips below R."""
    rng = np.random.default_rng(3)
    rgb = np.concatenate([rng.uniform(0, 8, (4000, 3)), rng.uniform(0, 0.05, (1000, 3))])
    r = 8.0
    m = ref.rgbm_scale(rgb, r)
    assert np.all(m * r >= rgb.max(-1))                  # ceil: rgb / (R M) <= 1
    err = np.abs(ref.rgbm_round_trip(rgb, r) - rgb)
    assert np.all(err <= (r * m / 510.0)[:, None] * (1 + 1e-12))
    assert err.max() > 0.8 * (r / 510.0) * 0.9           # the bound is nearly reached


@pytest.mark.parametrize("backend", BACKENDS)
def test_rgbm_round_trip_through_the_generated_passes(backend, capsys):
    require_runner(backend)
    size = (128, 96)
    hdr = api.default_inputs("water_rgbm_encode", size)["hdr"]
    for r in (6.0, 8.0):
        enc = api.run_technique("water_rgbm_encode", {"hdr": hdr}, {"range": r}, backend)
        stored = quantize(enc["rgbm"], "unorm8")          # the RGBA8 target's store
        dec = api.run_technique("water_rgbm_decode", {"rgbm": stored}, {"range": r},
                                backend)["hdr"][..., :3].astype(np.float64)
        x = np.minimum(hdr[..., :3].astype(np.float64), r)   # beyond R saturates
        step = r * stored[..., 3:4].astype(np.float64) / 255.0
        err = np.abs(dec - x)
        # half a step of rounding, plus float32 encode/decode (<= 1e-6 relative to R)
        assert np.all(err <= step / 2.0 + 1e-5), err.max()
        # the 8-bit codes equal the reference's round trip exactly, except where the
        # float32 encode (or the float32 store) sits within its error of a tie: one step
        want = ref.rgbm_round_trip(hdr[..., :3].astype(np.float64), r)
        off = np.abs(dec - want) > 1e-5
        assert off.mean() < 1e-2, off.mean()            # measured 0.07 % (R = 8)
        rel = err.max(-1) / np.maximum(x.max(-1), 1e-6)
        with capsys.disabled():
            print(f"\nRGBM8 R={r:g} ({backend}): max abs {err.max():.3g}, "
                  f"max rel {rel.max():.3g}, PSNR "
                  f"{20 * np.log10(x.max() / np.sqrt(np.mean(err ** 2))):.1f} dB")


def test_the_example_scene_validates():
    for b in BACKENDS:
        require_runner(b)
    report = api.validate_file(EXAMPLES / "water.sg", size=(64, 48))
    assert report.ok, report.failures
    assert {c.technique for c in report.cases} == {
        "water_gerstner", "water_rgbm_encode", "water_rgbm_decode", "water_surface",
        "water_underwater", "water_caustics", "water_swamp"}


UNDER = {n: p.default for n, p in techniques()["water_underwater"].params.items()}


def _white_bottom(size=(96, 64)):
    """The validation scene with a white back buffer (its depths kept) and flat water."""
    inputs = api.default_inputs("water_underwater", size)
    for name in ("backbuffer", "backbuffer_blur"):
        inputs[name] = inputs[name].copy()
        inputs[name][..., :3] = 1.0
    inputs["normal"] = np.broadcast_to([0.0, 1.0, 0.0, 0.0], inputs["normal"].shape).copy()
    return inputs


@pytest.mark.parametrize("backend", BACKENDS)
def test_extinction_decreases_with_ray_length_per_channel(backend):
    require_runner(backend)
    inputs = _white_bottom()
    out = api.run_technique("water_underwater", inputs,
                            UNDER | {"scattering": 0.0, "dispersion": 0.0}, backend)["color"]
    water = inputs["surface"][..., 3] > 0
    c, d = out[water][:, :3].astype(np.float64), out[water][:, 3].astype(np.float64)
    assert d.max() > 3.0 and d.min() < 0.5                   # a real range of depths
    order = np.argsort(d)
    for ch in range(3):                                      # monotonic in D, each channel
        assert np.all(np.diff(c[order, ch]) <= 1e-6), ch
    ext = np.asarray(UNDER["extinction"])
    # exp(-extinction D) of its own D: exp on llvmpipe 11 ULP, on values <= 1
    assert np.abs(c - np.exp(-ext * d[:, None])).max() < 1e-5
    deep = d > 1.0                                           # red goes first, then green
    assert np.all(c[deep, 0] < c[deep, 1]) and np.all(c[deep, 1] < c[deep, 2])


@pytest.mark.parametrize("backend", BACKENDS)
def test_scattering_tends_to_the_scatter_colour(backend):
    require_runner(backend)
    inputs = _white_bottom()
    colour = [0.1, 0.3, 0.2]
    out = api.run_technique("water_underwater", inputs,
                            UNDER | {"scattering": 40.0, "scatter_color": colour}, backend)
    c = out["color"].astype(np.float64)
    far = (inputs["surface"][..., 3] > 0) & (c[..., 3] > 0.5)   # exp(-20): fully scattered
    assert far.sum() > 100
    assert np.abs(c[far][:, :3] - colour).max() < 1e-6


CAUSTICS = {n: p.default for n, p in techniques()["water_caustics"].params.items()}


@pytest.mark.parametrize("backend", BACKENDS)
def test_caustics_only_under_water_and_attenuated_by_extinction(backend):
    require_runner(backend)
    size = (96, 64)
    inputs = api.default_inputs("water_caustics", size)
    bb = inputs["backbuffer"].astype(np.float64)
    run = lambda **p: api.run_technique("water_caustics", inputs, CAUSTICS | p,  # noqa: E731
                                        backend)["color"].astype(np.float64)
    lit, clear = run(), run(extinction=[0.0, 0.0, 0.0])
    cam = ref.Camera(CAUSTICS, size[1], size[0])
    below = -cam.reconstruct(ref.pixel_uv(size[1], size[0]), bb[..., 3])[..., 1]
    dry = below < -1e-3
    assert dry.sum() > 100 and np.array_equal(lit[dry], bb[dry].astype(np.float32))
    assert np.all(lit[..., :3] >= bb[..., :3] * (1 - 1e-6))       # caustics only add light
    # light = bottom * intensity * c * fade * exp(-extinction * below): the ratio to the
    # unattenuated run is the extinction alone, per channel
    gain, gain0 = lit[..., :3] / bb[..., :3] - 1.0, clear[..., :3] / bb[..., :3] - 1.0
    wet = (below > 0.3) & (gain0.min(-1) > 0.05)
    assert wet.sum() > 100
    want = np.exp(-np.asarray(CAUSTICS["extinction"]) * below[wet][:, None])
    assert np.abs(gain[wet] / gain0[wet] - want).max() < 1e-3


SWAMP = {n: p.default for n, p in techniques()["water_swamp"].params.items()}


@pytest.mark.parametrize("backend", BACKENDS)
def test_swamp_is_a_solid_colour_lit_by_the_shadow_mask(backend):
    """No extinction (slide 102): dense enough, the light from below is murk_color times the
    blurred sun-shadow mask's lighting, the same in every channel's proportion."""
    require_runner(backend)
    inputs = api.default_inputs("water_swamp", (96, 64))
    inputs["reflection"] = np.zeros_like(inputs["reflection"])      # decodes to black
    murk = np.asarray([0.2, 0.3, 0.1])
    out = api.run_technique("water_swamp", inputs, SWAMP | {
        "density": 100.0, "sun_color": [0.0, 0.0, 0.0], "murk_color": murk.tolist()},
        backend)["color"][..., :3].astype(np.float64)
    deep = (inputs["surface"][..., 3] > 0) & (inputs["depth"][..., 3] > 0.5)
    assert deep.sum() > 100
    k = out[deep] / murk                                  # (1 - F) * mix(floor, 1, shadow)
    assert np.abs(k - k.mean(-1, keepdims=True)).max() < 1e-5
    assert k.max() / k.min() > 1.5                        # sun and shadow both present
