"""The FFT ocean's declared data (seed slide 84; Tessendorf, "Simulating Ocean Water", 2001):
the transform size, the gravity constant and Phillips' spectrum (Tessendorf eq. 40, with the
small-wave suppression exp(-k^2 l^2) of eq. 41), read by the templates (the size), the
references and the input generators alike."""
from __future__ import annotations

import numpy as np

from . import table

FFT_SIZE = 64              # N: the field is N x N texels (the top-left of its resource)
FFT_LOG2 = 6               # log2 N radix-2 stages per direction
FFT_PASSES = 2 * FFT_LOG2  # water_fft_butterfly's `repeat`: horizontal, then vertical
GRAVITY = 9.81             # m/s^2


@table("water_fft_size")
def water_fft_size() -> int:
    return FFT_SIZE


@table("water_fft_spans")
def water_fft_spans() -> list[str]:
    """The span 2^s of butterfly pass s along an axis (s < log2 N)."""
    return [str(1 << s) for s in range(FFT_LOG2)]


@table("water_fft_gravity")
def water_fft_gravity() -> float:
    return GRAVITY


@table("water_fft_rate")
def water_fft_rate() -> list[str]:
    """g / (2 pi) (m/s^2) as a double-float pair (hi, lo) of float32 values: with
    |k| = 2 pi |n| / patch, the frequency in cycles is (w / 2 pi)^2 = (g / 2 pi) |n| / patch,
    read by water_fft_spectrum's double-float phase."""
    rate = GRAVITY / (2.0 * np.pi)
    hi = np.float32(rate)
    lo = np.float32(rate - float(hi))
    return [repr(float(hi)), repr(float(lo))]


def wave_numbers(n: int, patch: float) -> tuple[np.ndarray, np.ndarray]:
    """(kx, kz) (n, n) of texel (x, y) of the spectrum in FFT order: index i < n / 2 is
    i cycles per patch, i >= n / 2 is i - n; k = 2 pi index / patch (rad/m)."""
    i = np.arange(n)
    f = np.where(i < n // 2, i, i - n) * (2.0 * np.pi / patch)
    kx, kz = np.meshgrid(f, f)
    return kx, kz


def phillips(kx: np.ndarray, kz: np.ndarray, amplitude: float, wind_speed: float,
             wind_dir: float, small_wave: float) -> np.ndarray:
    """P_h(k) = A exp(-1 / (k L)^2) / k^4 |k^ . w^|^2 exp(-k^2 l^2), L = V^2 / g; 0 at k = 0."""
    k2 = kx * kx + kz * kz
    big = wind_speed * wind_speed / GRAVITY
    safe = np.where(k2 > 0.0, k2, 1.0)
    cosw = (kx * np.cos(wind_dir) + kz * np.sin(wind_dir)) ** 2 / safe
    p = amplitude * np.exp(-1.0 / (safe * big * big)) / (safe * safe) * cosw \
        * np.exp(-safe * small_wave * small_wave)
    return np.where(k2 > 0.0, p, 0.0)
