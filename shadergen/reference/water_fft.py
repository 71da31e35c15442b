"""The FFT ocean's reference steps (seed slide 84; Tessendorf 2001), numpy float64: the
spectrum h~(k, t) and its slopes, and what the field holds after any number of the inverse
transform's radix-2 passes -- written from np.fft, not from a butterfly.

A radix-2 inverse FFT that sorts itself as it goes (Stockham) holds, after p passes along an
axis of N samples, N / 2^p interleaved inverse DFTs of length L = 2^p: sample q L + k is
sum_j x[q + j N / L] e^{+2 pi i j k / L} (p = 0: x itself; p = log2 N: N ifft(x)). `after`
computes that from x with np.fft.ifft, `before` recovers x from it with np.fft.fft."""
from __future__ import annotations

import numpy as np

from shadergen.tables.water_fft import GRAVITY, phillips, wave_numbers


def after(x: np.ndarray, p: int, axis: int) -> np.ndarray:
    """x (complex, N along `axis`) after p passes along that axis."""
    x = np.moveaxis(x, axis, -1)
    n, big = x.shape[-1], 1 << p
    sub = x.reshape(x.shape[:-1] + (big, n // big))        # [..., j, q] = x[q + j N / L]
    y = big * np.fft.ifft(sub, axis=-2)                      # [..., k, q]
    return np.moveaxis(np.swapaxes(y, -1, -2).reshape(x.shape), -1, axis)


def before(y: np.ndarray, p: int, axis: int) -> np.ndarray:
    """The x that `after(x, p, axis)` turned into y."""
    y = np.moveaxis(y, axis, -1)
    n, big = y.shape[-1], 1 << p
    blocks = np.swapaxes(y.reshape(y.shape[:-1] + (n // big, big)), -1, -2)   # [..., k, q]
    x = np.fft.fft(blocks, axis=-2) / big                    # [..., j, q]
    return np.moveaxis(x.reshape(y.shape), -1, axis)


def spectrum(noise: np.ndarray, params: dict, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The two complex spectra the transform carries, (n, n) each:
    c1 = h~ + i (i kx h~) (its transform is h + i dh/dx), c2 = i kz h~ (dh/dz), with
    h~(k, t) = h0(k) e^{i w t} + conj(h0(-k)) e^{-i w t}, h0 = xi sqrt(P_h / 2), w = sqrt(g k)
    (Tessendorf eqs. 25, 26, 42; the Nyquist row and column are zero: a real field's
    derivative has none)."""
    kx, kz = wave_numbers(n, params["patch"])
    ph = phillips(kx, kz, params["amplitude"], params["wind_speed"], params["wind_dir"],
                  params["small_wave"])
    xi = noise[:n, :n, 0].astype(np.float64) + 1j * noise[:n, :n, 1].astype(np.float64)
    h0 = xi * np.sqrt(ph / 2.0)
    h0m = np.roll(np.flip(h0, (0, 1)), 1, (0, 1))            # h0(-k): index -i mod n
    w = np.sqrt(GRAVITY * np.sqrt(kx * kx + kz * kz))
    t = params["time"]
    h = h0 * np.exp(1j * w * t) + np.conj(h0m) * np.exp(-1j * w * t)
    nyq = np.zeros((n, n), bool)
    nyq[n // 2, :] = nyq[:, n // 2] = True
    h = np.where(nyq, 0.0, h)
    return h + 1j * (1j * kx * h), 1j * kz * h


def pack(c1: np.ndarray, c2: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Two complex (n, n) fields as rgba (re c1, im c1, re c2, im c2) in the top-left of a
    (h, w, 4) image, zero elsewhere."""
    out = np.zeros(shape + (4,))
    n = c1.shape[0]
    out[:n, :n] = np.stack([c1.real, c1.imag, c2.real, c2.imag], -1)
    return out


def unpack(img: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    f = img[:n, :n].astype(np.float64)
    return f[..., 0] + 1j * f[..., 1], f[..., 2] + 1j * f[..., 3]
