"""Screen-space SSS at the seed's budget against the exact form: cost and error.

skin_sss_screen's knob `exact` (slides 61-63): false = the 9-tap weight table and one linear
tap of the skin-premultiplied light per offset (plus the skin_sss_premask pass over the
light buffer); true = the weights from the profile per pixel and 4 masked fetches per tap.
This prints, per form, the fetches and `exp` per skin pixel (counted from the template's
loops, stated below), the run time on every backend (the fastest of --repeat runs after one
that compiles, as `shadergen tune`), and the error over the skin pixels of the default
validation inputs against

- **truth**: the light buffer convolved with the whole six-Gaussian profile (GPU Gems 3
  ch. 14, Table 14-1), each texel weighted by the profile's exact mass over that texel (the
  2D Gaussians are separable: products of erf differences), masked by the skin bits and
  renormalised like the techniques, over a window of 10 mm (the widest Gaussian's mass
  beyond it is 1e-4 of its weight), at the exact form's per-axis footprint;
- **exact**: the exact form's float64 reference (what the cheaper form gives up against the
  shipped high-quality setting).

    python benchmarks/bench_sss.py [--size 256] [--repeat 5] [--target T ...]
"""
from __future__ import annotations

import argparse
import math

import numpy as np

from shadergen import api
from shadergen.reference import REFERENCES
from shadergen.render import render_variant
from shadergen.runners import BackendUnavailable, get_runner
from shadergen.tables.skin import VARIANCES, WEIGHTS
from shadergen.target import targets
from shadergen.techniques.skin_sss_screen.reference import footprint, skin_bit
from shadergen.tune import _best_seconds
from shadergen.validate import request_for

# per skin pixel, from the template (techniques/skin_sss_screen/main.j2): light fetches +
# depth fetches (the pixel, ddx and ddy: 2 each), and exp calls
COST = {
    False: {"fetches": "1 + 8 linear + 5 depth = 14, and 1 a pixel in skin_sss_premask",
            "exp": 0},
    True: {"fetches": "1 + 8 x 4 + 5 depth = 38", "exp": 6 + 6 * 8},
}


def _erf(x: np.ndarray) -> np.ndarray:
    """Abramowitz & Stegun 7.1.26 (|error| <= 1.5e-7): enough for a truth compared at 1e-4."""
    s, x = np.sign(x), np.abs(x)
    t = 1.0 / (1.0 + 0.3275911 * x)
    poly = t * (0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 +
                                                                          t * 1.061405429))))
    return s * (1.0 - poly * np.exp(-x * x))


def truth(inputs: dict, params: dict) -> np.ndarray:
    """The masked convolution with the whole profile, texel masses exact (module docstring)."""
    light = inputs["light"].astype(np.float64)
    h, w = light.shape[:2]
    fx, fy = footprint(inputs["depth"], params, h)
    ppm = (params["world_per_mm"] / fx, params["world_per_mm"] / fy)      # px per mm
    half = int(math.ceil(10.0 * max(float(np.max(p)) for p in ppm)))
    half = min(half, max(h, w))
    offs = np.arange(-half, half + 1)
    sd = np.sqrt(VARIANCES)[:, None, None]                                  # (6, 1, 1) mm

    def mass_1d(p):                       # (2 half + 1, 6, h, w): N(0, v) over each texel
        lo = (offs[:, None, None, None] - 0.5) / p / (sd * math.sqrt(2))
        hi = (offs[:, None, None, None] + 0.5) / p / (sd * math.sqrt(2))
        return 0.5 * (_erf(hi) - _erf(lo))

    mx, my = mass_1d(ppm[0]), mass_1d(ppm[1])
    m = skin_bit(light[..., 3]).astype(np.float64)
    acc, wsum = 0.0, 0.0
    yy, xx = np.mgrid[0:h, 0:w]
    for j, dy in enumerate(offs):
        yi = np.clip(yy + dy, 0, h - 1)
        for i, dx in enumerate(offs):
            xi = np.clip(xx + dx, 0, w - 1)
            k = np.einsum("ghw,gc->hwc", mx[i] * my[j], WEIGHTS)           # (h, w, 3)
            kept = k * m[yi, xi][..., None]
            acc = acc + kept * light[yi, xi, :3]
            wsum = wsum + kept
    with np.errstate(invalid="ignore", divide="ignore"):    # no kept texel: not skin
        return acc / wsum


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--target", action="append")
    a = ap.parse_args(argv)
    size = (a.size, a.size)
    t = api.techniques()["skin_sss_screen"]
    defaults = {n: p.default for n, p in t.params.items()}
    inputs = api.default_inputs("skin_sss_screen", size)
    skin = skin_bit(inputs["light"][..., 3]) == 1
    true = truth(inputs, defaults)
    exact_ref = REFERENCES["skin_sss_screen"](inputs, defaults | {"exact": True})["scattered"]
    names = a.target or sorted(n for n, tg in targets().items() if tg.emits("skin_sss_screen"))

    def timed(technique, params, inp):
        out = {}
        for name in names:
            v = api._variant(technique, name, params)
            try:
                runner = get_runner(v.target.runner)
            except BackendUnavailable as e:
                out[name] = f"skipped ({e})"
                continue
            out[name] = _best_seconds(runner, request_for(v, render_variant(v), inp, size),
                                      a.repeat)[0]
        return out

    pre = timed("skin_sss_premask", {}, api.default_inputs("skin_sss_premask", size))
    print(f"skin_sss_screen at {a.size}x{a.size}, {int(skin.sum())} skin pixels, default "
          f"parameters; errors over the skin pixels, rgb")
    head = ["exact", "fetches / skin px", "exp / px", "RMSE vs truth", "max vs truth",
            "RMSE vs exact form", "max vs exact form"] + [f"{n} ms" for n in names]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for exact in (False, True):
        ref = REFERENCES["skin_sss_screen"](inputs, defaults | {"exact": exact})["scattered"]
        e_true = (ref[..., :3] - true)[skin]
        e_exact = (ref[..., :3] - exact_ref[..., :3])[skin]
        secs = timed("skin_sss_screen", {"exact": exact}, inputs)
        cells = [str(exact).lower(), COST[exact]["fetches"], str(COST[exact]["exp"]),
                 f"{np.sqrt(np.mean(e_true ** 2)):.3g}", f"{np.max(np.abs(e_true)):.3g}",
                 f"{np.sqrt(np.mean(e_exact ** 2)):.3g}", f"{np.max(np.abs(e_exact)):.3g}"]
        for n in names:
            s = secs[n]
            if isinstance(s, str):
                cells.append(s)
            else:
                extra = pre[n] if not exact and not isinstance(pre[n], str) else 0.0
                cells.append(f"{s * 1e3:.2f}" + (f" + {extra * 1e3:.2f} premask" if extra else ""))
        print("| " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
