"""water_rgbm_encode (catalogue section 7, seed slide 86): behaviour that can fail -- an
RGBM8 round trip through the generated encode pass, an 8-bit store and the generated decode
pass (water_rgbm_decode) errs by at most half a quantization step; the reflection buffer the
inputs store (shadergen/codecs.py) is this reference's encoding.
Validation on every target is tests/test_catalogue.py's."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen import api, codecs
from shadergen.inputs import quantize
from shadergen.target import targets
from shadergen.techniques.water_rgbm_encode import reference as ref
from shadergen.testing import require_runner

TARGETS = sorted(targets())   # every backend, each skipped where its runner cannot start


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


@pytest.mark.parametrize("backend", TARGETS)
def test_rgbm_round_trip_through_the_generated_passes(backend, capsys):
    require_runner(targets()[backend].runner)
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


def test_the_stored_reflection_is_this_references_encoding():
    """shadergen/codecs.py (what the input generators store) and the reference (written
    from the formula on its own) encode alike, bit for bit."""
    rng = np.random.default_rng(5)
    rgb = np.concatenate([rng.uniform(0, 9, (4000, 3)), rng.uniform(0, 0.05, (1000, 3)),
                          np.zeros((1, 3))])
    for r in (6.0, 8.0):
        assert np.array_equal(codecs.rgbm_scale(rgb, r), ref.rgbm_scale(rgb, r))
        assert np.array_equal(codecs.rgbm_encode(rgb, r), ref.rgbm_encode(rgb, r))
