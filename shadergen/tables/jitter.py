"""Jittering's sample tables (Drobot slides 6-13): the disc offsets and alternating patterns
that jitter_*, shadow_dp_pcf and skin_sss_screen fold into constant arrays.

Computed once per (size, kind), deterministically, rounded to float32, and read by the
templates (through `tables.<name>`), the references and the tests alike: a table is a declared
constant of the technique, like a parameter value.
"""
from __future__ import annotations

import functools
import math

import numpy as np

from ..target import format_float
from . import table

DISK_KINDS = ("uniform", "poisson")
HEX_DENSITY = math.pi / (2 * math.sqrt(3))    # 0.9069: densest packing of equal discs


def poisson_bound(n: int) -> float:
    """Largest possible minimum distance of n points in the unit disc (disc-packing bound:
    n discs of radius d/2 fit in the disc of radius 1 + d/2 at density <= 0.9069)."""
    c = math.sqrt(HEX_DENSITY / n)
    return 2 * c / (1 - c) if c < 1 else 2.0


@functools.cache
def _poisson(n: int) -> tuple[np.ndarray, float]:
    """Dart throwing with a fixed seed: start at 0.8 x the packing bound and shrink the
    distance 3 % per failed round of 4000 darts; returns (points, guaranteed min distance).

    Dart k of a round is (sqrt(u[2k]), 2 pi u[2k+1]) of the generator's stream, and is kept
    when it is at least d from every dart kept before it. Computed greedily: each kept dart
    strikes out, in one array operation, every later dart within d of it, so a round costs
    one operation per kept dart, not one per dart. The stream, the trigonometry (math's, per
    dart) and every comparison are those of the one-dart-at-a-time loop, so the table is
    the same to the bit (tests/test_speedups.py checks it against that loop)."""
    rng = np.random.default_rng(7919 + n)
    d = 0.8 * min(poisson_bound(n), 2.0)
    darts = 4000
    while True:
        u = rng.uniform(size=2 * darts)           # = 2 * darts scalar uniform() calls
        r, a = np.sqrt(u[0::2]), (2 * math.pi) * u[1::2]
        angles = a.tolist()
        c = np.stack([r * np.fromiter(map(math.cos, angles), float, darts),
                      r * np.fromiter(map(math.sin, angles), float, darts)], -1)
        alive = np.ones(darts, bool)
        kept, i = [], 0
        while True:
            ahead = np.flatnonzero(alive[i:])
            if ahead.size == 0:
                break
            i += int(ahead[0])
            kept.append(i)
            if len(kept) == n:
                return c[kept].copy(), d
            alive[i + 1:] &= _far_enough(c[i + 1:] - c[i], d)
            i += 1
        d *= 0.97


def _far_enough(delta: np.ndarray, d: float) -> np.ndarray:
    """np.hypot(*delta.T) >= d, exactly, at the price of squares: hypot is computed only
    where the squared length is too close to d^2 for the squares to decide."""
    q = delta[:, 0] * delta[:, 0] + delta[:, 1] * delta[:, 1]
    out = q >= d * d
    near = np.flatnonzero(np.abs(q - d * d) <= 1e-9 * d * d)
    if near.size:
        out[near] = np.hypot(delta[near, 0], delta[near, 1]) >= d
    return out


def _poisson_one_dart_at_a_time(n: int) -> tuple[np.ndarray, float]:
    """The plain loop _poisson computes (kept for the test that they agree)."""
    rng = np.random.default_rng(7919 + n)
    d = 0.8 * min(poisson_bound(n), 2.0)
    while True:
        pts = np.zeros((n, 2))
        count = 0
        for _ in range(4000):
            r, a = math.sqrt(rng.uniform()), rng.uniform(0.0, 2 * math.pi)
            c = np.array([r * math.cos(a), r * math.sin(a)])
            if count == 0 or np.min(np.hypot(*(c - pts[:count]).T)) >= d:
                pts[count] = c
                count += 1
                if count == n:
                    return pts, d
        d *= 0.97


@functools.cache
def disk_table(n: int, kind: str) -> np.ndarray:
    """n offsets in the unit disc, (n, 2) float32-exact float64.

    uniform: Vogel's sunflower spiral, r = sqrt((i + 0.5) / n), angle = i x golden angle
    (Vogel 1979): equal area per point, deterministic. poisson: dart throwing (_poisson),
    every pair at least poisson_min_distance(n) apart."""
    if kind == "uniform":
        i = np.arange(n) + 0.5
        r, a = np.sqrt(i / n), (np.arange(n)) * math.pi * (3 - math.sqrt(5))
        pts = np.stack([r * np.cos(a), r * np.sin(a)], -1)
    elif kind == "poisson":
        pts = _poisson(n)[0]
    else:
        raise ValueError(f"disk kind {kind!r}: one of {DISK_KINDS}")
    return pts.astype(np.float32).astype(np.float64)


def poisson_min_distance(n: int) -> float:
    """The minimum pair distance the poisson table of n points was built to keep."""
    return _poisson(n)[1]


def square_ring(k: int) -> np.ndarray:
    """4k points on the boundary of the square [-0.5, 0.5]^2 at angles j * 90 / k degrees:
    the footprint of slide 11's PCF patterns (k = 2: gPCFJitter1/2, the plus and the cross
    of a 3x3 neighbourhood)."""
    a = np.arange(4 * k) * (math.pi / 2) / k
    c, s = np.cos(a), np.sin(a)
    r = 0.5 / np.maximum(np.abs(c), np.abs(s))
    return np.round(np.stack([r * c, r * s], -1), 12)


def texel_footprint(n: int) -> np.ndarray:
    """The n integer texel offsets nearest the centre (the centre left out), by distance then
    angle from +x: the 8 of a 3x3 neighbourhood for n = 8, the plus then the cross. For
    patterns without filtering (slide 8): every sample lands on a texel centre."""
    r = int(math.ceil(math.sqrt(n))) + 1
    pts = [(x, y) for y in range(-r, r + 1) for x in range(-r, r + 1) if (x, y) != (0, 0)]
    pts.sort(key=lambda p: (p[0] ** 2 + p[1] ** 2, math.atan2(p[1], p[0]) % (2 * math.pi)))
    return np.array(pts[:n], np.float64)


def interleave(pts: np.ndarray, k: int) -> np.ndarray:
    """k patterns from a footprint: points sorted by angle, pattern j takes ranks j, j + k,
    ..., so each pattern spans every direction and the k together cover it once."""
    order = np.argsort(np.arctan2(pts[:, 1], pts[:, 0]) % (2 * math.pi), kind="stable")
    pts = pts[order]
    return np.stack([pts[j::k] for j in range(k)])


@functools.cache
def alternating_table(k: int, m: int, kind: str) -> np.ndarray:
    """k patterns of m taps, (k, m, 2): a footprint of k*m points cut into k interleaved
    patterns (points sorted by angle, pattern j takes ranks j, j + k, j + 2k, ...), so each
    pattern spans every direction and the k together cover the whole footprint once.
    kind: uniform | poisson (a disc table of k*m points) | square_ring (m = 4, slide 11) |
    texel (the k*m nearest integer texel offsets, texel_footprint)."""
    if kind == "square_ring":
        if m != 4:
            raise ValueError("square_ring patterns have 4 taps (slide 11)")
        pts = square_ring(k)
    elif kind == "texel":
        pts = texel_footprint(k * m)
    else:
        pts = disk_table(k * m, kind)
    return interleave(pts, k).astype(np.float32).astype(np.float64)


def pattern_stride(k: int) -> int:
    """Pattern of pixel (x, y) = (x + y * stride) % k: stride 1 for k <= 3 (k = 2 is slide
    11's (x + y) % 2 checkerboard), k // 2 above, so for k = 4 every 2x2 block holds all 4."""
    return max(1, k // 2)


def _spell(pts) -> list[str]:
    return [f"vec2({format_float(x + 0.0)}, {format_float(y + 0.0)})"  # + 0.0: no -0.0
            for x, y in np.reshape(pts, (-1, 2))]


@table("jitter_disk")
def jitter_disk(n, kind) -> list[str]:
    """disk_table spelled as dialect vec2 literals."""
    return _spell(disk_table(int(n), str(kind)))


@table("jitter_alternating")
def jitter_alternating(k, m, kind) -> list[str]:
    """alternating_table spelled as dialect vec2 literals, index = pattern * m + tap."""
    return _spell(alternating_table(int(k), int(m), str(kind)))


@table("jitter_alternating_texel")
def jitter_alternating_texel(k, m) -> list[str]:
    """The texel patterns as ivec2 literals, index = pattern * m + tap."""
    return [f"ivec2({int(x)}, {int(y)})"
            for x, y in alternating_table(int(k), int(m), "texel").reshape(-1, 2)]


@table("jitter_pattern_stride")
def jitter_pattern_stride(k) -> int:
    return pattern_stride(int(k))
