"""The FFT ocean's transform (seed slide 84; Tessendorf 2001): each butterfly pass reads its
place in the chain from `stage` and matches the reference at every place on every backend;
the reference chain is N^2 ifft2 (np.fft) of the spectrum; a backend's whole chain is within
the radix-2 FFT's error bound of it; the spectrum is Hermitian where it must be. The chain
also runs in the frame (examples/frame.sg, material `ocean`; `validate --frame`)."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen import api
from shadergen.catalog import techniques
from shadergen.reference.water_fft import spectrum, unpack
from shadergen.tables.water_fft import FFT_LOG2, FFT_PASSES, FFT_SIZE as N
from shadergen.target import targets
from shadergen.testing import require_runner

TARGETS = sorted(targets())
SPECTRUM = {n: p.default for n, p in techniques()["water_fft_spectrum"].params.items()}
TOL = techniques()["water_fft_butterfly"].tolerance.max_abs
U = 2.0 ** -24                       # float32 unit roundoff


def test_the_declared_chain_is_the_transform_size():
    assert techniques()["water_fft_butterfly"].repeat == FFT_PASSES == 2 * FFT_LOG2
    assert 1 << FFT_LOG2 == N
    for t in ("water_fft_spectrum", "water_fft_butterfly", "water_fft_normal"):
        assert techniques()[t].min_size == (N, N)


def _chain(backend, size=(N, N)):
    """The spectrum, then the 12 passes, on `backend` (None: the references), each pass's
    backend result also checked against the reference on the same input."""
    inp = api.default_inputs("water_fft_spectrum", size)
    run = (lambda t, i: api.run_reference(t, i)) if backend is None else \
        (lambda t, i: api.run_technique(t, i, None, backend))
    sp = run("water_fft_spectrum", inp)
    field, stage, worst = sp["spectrum"].astype(np.float64), sp["stage"], 0.0
    for s in range(FFT_PASSES):
        out = run("water_fft_butterfly", {"field": field, "stage": stage})
        if backend is not None:
            ref = api.run_reference("water_fft_butterfly", {"field": field, "stage": stage})
            worst = max(worst, float(np.abs(out["result"] - ref["result"]).max()))
        assert np.all(out["next_stage"][..., 0] == s + 1)
        field, stage = out["result"].astype(np.float64), out["next_stage"]
    return inp, field, worst


def test_the_reference_chain_is_the_inverse_fft():
    """12 reference passes = N^2 ifft2 of the spectrum, float64 throughout (the functions
    themselves: api.run_reference stores each result as float32, as a frame does); the
    texels outside N x N stay 0; the field is the height and both slopes (dh/dz's imaginary
    part 0)."""
    from shadergen.techniques.water_fft_butterfly.reference import water_fft_butterfly
    from shadergen.techniques.water_fft_spectrum.reference import water_fft_spectrum
    inp = api.default_inputs("water_fft_spectrum", (N + 8, N + 4))
    sp = water_fft_spectrum(inp, SPECTRUM)
    field, stage = sp["spectrum"], sp["stage"]
    for _ in range(FFT_PASSES):
        out = water_fft_butterfly({"field": field, "stage": stage}, {})
        field, stage = out["result"], out["next_stage"]
    c1, c2 = spectrum(inp["noise"], SPECTRUM, N)
    g1, g2 = unpack(field, N)
    assert np.abs(g1 - N * N * np.fft.ifft2(c1)).max() < 1e-12
    assert np.abs(g2 - N * N * np.fft.ifft2(c2)).max() < 1e-12
    assert np.abs(g2.imag).max() < 1e-12
    assert not field[N:].any() and not field[:, N:].any()
    # the slopes are the height's: dh/dx by the spectral derivative vs central differences
    h, sx = g1.real, g1.imag
    fd = (np.roll(h, -1, 1) - np.roll(h, 1, 1)) / (2 * SPECTRUM["patch"] / N)
    assert np.corrcoef(fd.ravel(), sx.ravel())[0, 1] > 0.9


@pytest.mark.parametrize("backend", TARGETS)
def test_every_pass_and_the_whole_chain_on_every_backend(backend):
    """Each pass within its tolerance of the reference on the same input; the chained result
    within the radix-2 FFT's bound of np.fft (Higham, Accuracy and Stability of Numerical
    Algorithms, 2nd ed., Thm. 24.2): ||y^ - y||_2 / ||y||_2 <= k eta / (1 - k eta), k = log2 N^2
    passes, eta = mu + gamma_4 (sqrt 2 + mu), mu = the twiddles' error (float32 pi: 8.7e-8,
    cos and sin ~4 ULP: 2.4e-7; 4e-7 taken), gamma_4 = 4u / (1 - 4u)."""
    require_runner(targets()[backend].runner)
    inp, field, worst = _chain(backend)
    assert worst < TOL, worst
    c1, c2 = spectrum(inp["noise"], SPECTRUM, N)
    want = np.stack([N * N * np.fft.ifft2(c1), N * N * np.fft.ifft2(c2)])
    got = np.stack(unpack(field, N))
    k, mu, g4 = 2 * FFT_LOG2, 4e-7, 4 * U / (1 - 4 * U)
    eta = mu + g4 * (np.sqrt(2.0) + mu)
    rel = np.linalg.norm(got - want) / np.linalg.norm(want)
    assert rel <= k * eta / (1 - k * eta), rel
    assert rel > 0.0        # float32 did round: the comparison is live


@pytest.mark.parametrize("backend", TARGETS)
def test_the_slope_spectrum_is_hermitian(backend):
    """c2 = i kz h~ of a real field: c2(-k) = conj(c2(k)) (the mirrored texel read right);
    texels outside N x N and the Nyquist row and column are 0."""
    require_runner(targets()[backend].runner)
    inp = api.default_inputs("water_fft_spectrum", (N + 8, N))
    out = api.run_technique("water_fft_spectrum", inp, None, backend)["spectrum"]
    _, c2 = unpack(out, N)
    mirror = np.roll(np.flip(c2, (0, 1)), 1, (0, 1))
    assert np.abs(mirror - np.conj(c2)).max() < 1e-6
    assert np.abs(c2).max() > 1e-3
    assert not out[:, N:].any() and not out[N // 2].any() and not out[:, N // 2].any()


def test_a_wrong_twiddle_sign_is_caught():
    """The forward transform's twiddles (e^{-i pi c / m}) instead: the reference chain moves
    by far more than the passes' tolerance, so a backend doing so fails validation."""
    inp = api.default_inputs("water_fft_spectrum", (N, N))
    c1, _ = spectrum(inp["noise"], SPECTRUM, N)
    inverse = N * N * np.fft.ifft2(c1)
    forward = np.fft.fft2(c1)
    assert np.abs(inverse - forward).max() > 1e4 * TOL
