"""water_caustics (catalogue section 7, seed slide 95): behaviour that can fail -- caustics
light only the bottom under water, attenuated by extinction. Validation on every target is
tests/test_catalogue.py's."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen import api
from shadergen.catalog import techniques
from shadergen.reference.texture import pixel_uv
from shadergen.reference.water_optics import Camera
from shadergen.target import targets
from shadergen.testing import require_runner

TARGETS = sorted(targets())   # every backend, each skipped where its runner cannot start

CAUSTICS = {n: p.default for n, p in techniques()["water_caustics"].params.items()}


@pytest.mark.parametrize("backend", TARGETS)
def test_caustics_only_under_water_and_attenuated_by_extinction(backend):
    require_runner(targets()[backend].runner)
    size = (96, 64)
    inputs = api.default_inputs("water_caustics", size)
    bb = inputs["backbuffer"].astype(np.float64)
    run = lambda **p: api.run_technique("water_caustics", inputs, CAUSTICS | p,  # noqa: E731
                                        backend)["color"].astype(np.float64)
    lit, clear = run(), run(extinction=[0.0, 0.0, 0.0])
    cam = Camera(CAUSTICS, size[1], size[0])
    below = -cam.reconstruct(pixel_uv(size[1], size[0]), bb[..., 3])[..., 1]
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


def _template_constants() -> dict[str, tuple[float, float]]:
    import re
    from pathlib import Path
    text = (Path(__file__).parent / "main.j2").read_text()
    return {m[0]: (float(m[1]), float(m[2])) for m in
            re.findall(r"vec2 (k\w+) = vec2\(([-0-9.e]+), ([-0-9.e]+)\);", text)}


def test_phase_constants_are_float32_pairs_of_k_over_two_pi():
    """The large phases' cycles-per-radian constants k / (2 pi) in main.j2 are the float32
    pair (hi, lo) nearest the real value: each within 2^-48 relative (a float32 hi and its
    float32 remainder); a constant of float32 precision alone would err by ~1e-2 rad at 1e6."""
    c = np.sqrt(0.75)
    want = {"k1": 1.0, "k08": 0.8, "k09": 0.9, "k065": 0.65, "k13c": 1.3 * c,
            "k104c": 0.8 * 1.3 * c, "k052": 0.8 * 0.65, "k0585": 0.9 * 0.65,
            "k117c": 0.9 * 1.3 * c}
    got = _template_constants()
    assert sorted(got) == sorted(want)
    for name, k in want.items():
        hi, lo = got[name]
        v = k / (2 * np.pi)
        assert np.float32(hi) == hi and np.float32(lo) == lo
        assert hi == np.float32(v) and abs(hi + lo - v) <= 2.0 ** -48 * v, name


# the stress finding (technique.toml's [stress] case): the eye 7 km away, scale 89 rad/m and
# drift 61 m/s at 157 s put the layers' argument near 1e6 rad (float32 step 0.06 rad): 1.2e-2
# against 1e-3 before the large phases were reduced; float32-exact values, what a uniform holds
FAR = {"eye": [7340.77880859375, -2355.2509765625, -1441.111572265625],
       "look_at": [-4690.61328125, -2173.583984375, 8160.26611328125],
       "drift": [-32.50440979003906, 60.749855041503906, 0.005599068943411112,
                 58.361915588378906],
       "scale": 88.8667984008789, "time": 157.3998565673828, "focal": 75.83631134033203,
       "intensity": [15.362131118774414, 8.471770286560059, 0.47765493392944336],
       "extinction": [25.920852661132812, 11.076359748840332, 0.0006370468181557953],
       "shore_fade": 37.119651794433594}
# and every range at its far end: eye 10 km out, drift 100 m/s at 600 s, scale 100: 7e6 rad
FARTHEST = {"eye": [10000.0, -5.0, -10000.0], "look_at": [9990.0, -9.0, -9990.0],
            "drift": [100.0, -100.0, 100.0, 99.0], "scale": 100.0, "time": 600.0,
            "focal": 100.0, "intensity": [1.0, 1.0, 1.0]}


@pytest.mark.parametrize("params", [FAR, FARTHEST], ids=["eye_7km", "range_ends"])
@pytest.mark.parametrize("backend", TARGETS)
def test_far_eye_and_fast_drift_validate(backend, params):
    require_runner(targets()[backend].runner)
    res = api.validate_technique("water_caustics", params, [backend], size=(48, 32))
    b = res.backends[0]
    assert b.status == "ok", (b.status, b.message, {k: m.max_abs for k, m in b.metrics.items()})
