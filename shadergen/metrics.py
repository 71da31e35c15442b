"""Error metrics between two images, and the one tolerance check everything uses.

`compare` is the single place that decides pass/fail (loopy keeps its tolerance check in one
replaceable function too): an output passes when it has no NaN/Inf where the reference is
finite and its largest absolute error is within the technique's tolerance
(techniques/<name>/technique.toml, [tolerance], with its reason). Every other figure is
reported, not judged: relative error, RMSE, PSNR, the ULP distribution, the share of pixels
over tolerance.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# Relative error is |c - r| / max(|r|, REL_FLOOR), so values near zero do not explode.
REL_FLOOR = 1e-6
_FLT_MAX = np.finfo(np.float32).max
_TOP_SPACING = float(_FLT_MAX) - float(np.nextafter(_FLT_MAX, np.float32(0)))


@dataclass
class Metrics:
    max_abs: float
    rmse: float
    max_rel: float
    nonfinite: int          # NaN/Inf in the candidate where the reference is finite
    over: float             # share of pixels with a channel over tolerance (or non-finite)
    tolerance: float
    psnr: float = math.inf  # dB, peak = largest |reference| value (1 if all zero)
    ulp_p50: float = 0.0    # |c - r| in units of float32 spacing at r (finite values)
    ulp_p99: float = 0.0
    ulp_max: float = 0.0
    nan: int = 0
    inf: int = 0
    worst: tuple[int, int, int] | None = None   # (x, y, channel) of max_abs
    relative: bool = False  # max_abs (and what is judged) is |c - r| / max(1, |r|)
    # False: measured and reported, not judged (a precision mode no specification bounds:
    # precision_modes.gated); `within` still says whether it met the tolerance
    gated: bool = True

    @property
    def within(self) -> bool:
        return self.nonfinite == 0 and self.max_abs <= self.tolerance

    @property
    def ok(self) -> bool:
        return self.within or not self.gated

    def to_json(self) -> dict:
        def num(x):    # JSON has no inf/nan
            return float(x) if math.isfinite(x) else None
        return {"max_abs": num(self.max_abs), "max_rel": num(self.max_rel),
                "rmse": num(self.rmse), "psnr_db": num(self.psnr),
                "ulp": {"p50": num(self.ulp_p50), "p99": num(self.ulp_p99),
                        "max": num(self.ulp_max)},
                "nonfinite": self.nonfinite, "nan": self.nan, "inf": self.inf,
                "over_tolerance": self.over, "tolerance": self.tolerance,
                "worst": list(self.worst) if self.worst else None, "ok": self.ok,
                **({"relative": True} if self.relative else {}),
                **({} if self.gated else {"gated": False, "within": self.within})}


def ulp_error(candidate: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """|c - r| / spacing of float32 at |r|: exact for two float32 images (GLSL vs OpenCL), and
    for a float64 reference the error in units of the float32 grid the result lives on."""
    r = np.abs(np.asarray(reference, np.float64))
    with np.errstate(over="ignore"):        # |r| beyond float32's range rounds to inf
        spacing = np.spacing(r.astype(np.float32)).astype(np.float64)
    spacing = np.where(np.isfinite(spacing), spacing, _TOP_SPACING)  # FLT_MAX and above
    return np.abs(np.asarray(candidate, np.float64) - reference) / spacing


def abs_diff(candidate: np.ndarray, reference: np.ndarray, channels: int = 4) -> np.ndarray:
    """Per-pixel largest absolute error over the channels, (H, W) float64; +inf where the
    candidate is NaN/Inf and the reference is finite, 0 where the reference is not finite."""
    c = np.asarray(candidate, np.float64)[..., :channels]
    r = np.asarray(reference, np.float64)[..., :channels]
    rf = np.isfinite(r)
    d = np.where(rf & np.isfinite(c), np.abs(c - r), 0.0)
    d = np.where(rf & ~np.isfinite(c), np.inf, d)
    return d.max(axis=-1) if d.ndim == 3 else d


def compare(candidate: np.ndarray, reference: np.ndarray, tolerance: float,
            channels: int = 4, relative: bool = False) -> Metrics:
    """`relative` (a technique's [tolerance] relative = true): the judged error, max_abs and
    `worst` are |c - r| / max(1, |r|); rmse, PSNR and ULPs stay absolute."""
    c = np.asarray(candidate, np.float64)[..., :channels]
    r = np.asarray(reference, np.float64)[..., :channels]
    if c.shape != r.shape:
        raise ValueError(f"shape {c.shape} vs reference {r.shape}")
    rf = np.isfinite(r)
    both = rf & np.isfinite(c)
    nan = int(np.count_nonzero(rf & np.isnan(c)))
    inf = int(np.count_nonzero(rf & np.isinf(c)))
    diff = np.where(both, np.abs(c - r), 0.0)
    judged = diff / np.maximum(1.0, np.abs(np.where(both, r, 0.0))) if relative else diff
    if diff.size == 0:
        return Metrics(0.0, 0.0, 0.0, 0, 0.0, tolerance)
    rel = diff / np.maximum(np.abs(np.where(rf, r, 0.0)), REL_FLOOR)
    rmse = float(np.sqrt(np.mean(diff ** 2)))
    peak = float(np.abs(r[rf]).max(initial=0.0)) or 1.0
    psnr = math.inf if rmse == 0.0 else 20.0 * math.log10(peak / rmse)
    ulp = ulp_error(c[both], r[both])
    p50, p99, umax = (np.percentile(ulp, [50, 99]).tolist() + [float(ulp.max())]) \
        if ulp.size else (0.0, 0.0, 0.0)
    bad = (judged > tolerance) | (rf & ~np.isfinite(c))
    per_pixel = bad.any(axis=-1) if bad.ndim == 3 else bad
    flat = int(np.argmax(np.where(rf & ~np.isfinite(c), np.inf, judged)))
    idx = np.unravel_index(flat, diff.shape)
    worst = (int(idx[1]), int(idx[0]), int(idx[2]) if len(idx) == 3 else 0) \
        if diff.ndim >= 2 else None
    return Metrics(max_abs=float(judged.max()), rmse=rmse, max_rel=float(rel.max()),
                   nonfinite=nan + inf, over=float(np.mean(per_pixel)), tolerance=tolerance,
                   psnr=psnr, ulp_p50=float(p50), ulp_p99=float(p99), ulp_max=float(umax),
                   nan=nan, inf=inf, worst=worst, relative=relative)


def compare_pair(a: np.ndarray, b: np.ndarray, tolerance: float, channels: int = 4,
                 relative: bool = False) -> Metrics:
    """Two backends against each other: `compare(a, b)`, except that a NaN/Inf on either
    side where the other is finite counts (the backends disagree about it). The way back
    needs only those counts and the pixels over tolerance, not a second full compare (its
    percentiles and ULP arrays cost as much as the first)."""
    m = compare(a, b, tolerance, channels, relative)
    x = np.asarray(a, np.float64)[..., :channels]
    y = np.asarray(b, np.float64)[..., :channels]
    if x.size == 0:
        return m
    xf, yf = np.isfinite(x), np.isfinite(y)
    nan, inf = int(np.count_nonzero(xf & np.isnan(y))), int(np.count_nonzero(xf & np.isinf(y)))
    m.nan += nan
    m.inf += inf
    m.nonfinite += nan + inf
    # max(abs_diff(a, b), abs_diff(b, a)): |a - b| where both are finite, inf where one is
    both = xf & yf
    scale = np.maximum(1.0, np.maximum(np.abs(np.where(both, x, 0.0)),
                                       np.abs(np.where(both, y, 0.0)))) if relative else 1.0
    both_ways = np.where(both, np.abs(np.where(both, x - y, 0.0)) / scale,
                         np.where(xf != yf, np.inf, 0.0))
    both_ways = both_ways.max(axis=-1) if both_ways.ndim == 3 else both_ways
    m.over = float(np.mean(both_ways > tolerance))
    return m
