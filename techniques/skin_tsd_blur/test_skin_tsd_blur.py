"""The texture-space diffusion chain (seed slides 58-60): the increments rebuild the
profile's variances, each pass reads its place in the chain from alpha (on every backend),
the chained reference turns an impulse into the profile's Gaussians, and the combine mixes
with the profile's weights. The chain runs in the frame: examples/frame.sg, `validate --frame`
(tests/test_frame*.py validate it on every backend)."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen import api
from shadergen.metrics import compare
from shadergen.tables.skin import SKIN_PROFILE, TSD_PASSES, tsd_increments
from shadergen.target import targets
from shadergen.testing import require_runner


def test_the_increments_add_up_to_each_gaussian_of_the_profile():
    assert TSD_PASSES == 12
    v = np.cumsum(tsd_increments())
    assert np.allclose(v, [x for x, _ in SKIN_PROFILE], atol=1e-12)
    assert all(i > 0 for i in tsd_increments())


def _chain_inputs(h, w, step, stretch=(0.5, 0.5), seed=0):
    rng = np.random.default_rng(seed)
    src = np.ones((h, w, 4))
    src[..., :3] = rng.uniform(0.2, 1.0, (h, w, 3))
    src[h // 2, :, :3] = 0.05                       # a crease along u and one along v
    src[:, w // 3, :3] = 0.05
    src[..., 3] = step
    st = np.zeros((h, w, 4))
    st[..., 0], st[..., 1] = stretch
    return {"source": src, "stretch": st}


@pytest.mark.parametrize("step", [0, 1, 6, 9, 10, 11])
@pytest.mark.parametrize("backend", sorted(targets()))
def test_each_pass_reads_its_place_in_the_chain_from_alpha(backend, step):
    """Pass s (the source's alpha) blurs by increment s // 2 along u (s even) or v (odd) and
    writes s + 1: the backend matches the reference at every place in the chain."""
    require_runner(targets()[backend].runner)
    inp = _chain_inputs(32, 40, step)
    params = {"world_per_mm": 0.2}
    out = api.run_technique("skin_tsd_blur", inp, params, backend=backend)["blurred"]
    ref = api.run_reference("skin_tsd_blur", inp, params)["blurred"]
    m = compare(out, ref, 1e-4, 4)
    assert m.ok, (backend, step, m.max_abs)
    assert np.all(out[..., 3] == step + 1)
    # along its axis only: rows constant along the pass's axis come through unchanged
    flat = _chain_inputs(32, 40, step)
    along_v = step % 2 == 1
    flat["source"][..., :3] = flat["source"][:1, :, :3] if along_v else flat["source"][:, :1, :3]
    flat["source"] = flat["source"].astype(np.float16).astype(np.float64)   # as stored
    same = api.run_technique("skin_tsd_blur", flat, params, backend=backend)["blurred"]
    assert np.allclose(same[..., :3], flat["source"][..., :3], atol=1e-6)
    assert np.max(np.abs(out[..., :3] - inp["source"][..., :3])) > 1e-2   # yet it blurs


def _run_chain(irr, stretch, world_per_mm):
    """The reference chain: 12 passes from the irradiance (a = 0)."""
    src, outs = irr, []
    for _ in range(TSD_PASSES):
        src = api.run_reference("skin_tsd_blur", {"source": src, "stretch": stretch},
                                {"world_per_mm": world_per_mm})["blurred"]
        outs.append(src)
    return outs


def test_the_chain_turns_an_impulse_into_the_profiles_gaussians():
    """An impulse line blurred along the chain: after pass 2g + 2 its spread along v is the
    g-th Gaussian's variance (in texels: sigma = sqrt(v) mm world_per_mm stretch size) times
    the second moment of listing 14-5's 7-bin curve, sum_k c_k (k - 3)^2 = 1.076 (the bins
    overstate the variance by 7.6 %), plus what linear filtering adds between taps (never
    negative; under 5 % from 5 texel^2 up); u passes leave it alone (a line along u)."""
    from shadergen.tables.skin import gauss_bins
    m2 = float(np.sum(np.array(gauss_bins()) * (np.arange(7) - 3.0) ** 2))
    assert abs(m2 - 1.0763) < 1e-4
    h, w = 256, 8
    irr = np.zeros((h, w, 4))
    irr[h // 2, :, :3] = 1.0
    st = np.zeros((h, w, 4))
    st[..., 0], st[..., 1] = 1.0, 1.0 / 0.4          # v spans 0.4 m of surface
    wpm = 0.01                                       # 1 mm of skin = 0.01 m
    outs = _run_chain(irr, st, wpm)
    y = np.arange(h) + 0.5
    for g, (var, _) in enumerate(SKIN_PROFILE):
        col = outs[2 * g + 1][:, 4, 0]
        assert abs(col.sum() - 1.0) < 1e-3            # energy kept (each pass stored half)
        mean = np.sum(col * y)
        got = np.sum(col * (y - mean) ** 2)
        want = var * (wpm * st[0, 0, 1] * h) ** 2      # mm^2 -> texel^2
        assert got >= m2 * want, (g, got, want)
        if want > 5.0:
            assert got < 1.05 * m2 * want, (g, got, want)
        assert np.allclose(outs[2 * g][:, 4, :3], (outs[2 * g - 1] if g else irr)[:, 4, :3],
                           atol=1e-3)                 # up to the half storage


@pytest.mark.parametrize("backend", sorted(targets()))
def test_the_combine_mixes_with_the_profiles_weights(backend):
    """Six constant textures c_i: on skin the combine gives sum_i w_i c_i per channel (the
    weights of Table 14-1), off skin 0."""
    require_runner(targets()[backend].runner)
    from shadergen.tables.skin import WEIGHTS
    h, w = 16, 24
    inp = api.default_inputs("skin_tsd_combine", (w, h))
    c = np.linspace(0.125, 0.75, 6)                  # exact in the half storage
    inp = dict(inp) | {f"gauss{i}": np.full((h, w, 4), c[i]) for i in range(6)}
    out = api.run_technique("skin_tsd_combine", inp, backend=backend)["diffused"]
    skin = inp["uv"][..., 2] > 0.5
    assert skin.any() and (~skin).any()
    assert np.allclose(out[skin][:, :3], c @ WEIGHTS, atol=1e-6)
    assert np.all(out[~skin] == 0.0)
