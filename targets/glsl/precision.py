"""GLSL's precision promises for the builtins of the dialect (shadergen/parity.py BUILTINS),
float32: GLSL 4.50 s4.7.1, which GLSL ES 3.10 s4.5.1 repeats for highp (so glsl_es, whose
target.toml inherits `precision_spec = "glsl"`, is bound by this table too).

a/b 2.5 ULP; exp/exp2 (3 + 2|x|) ULP; log/log2 3 ULP outside [0.5, 2], absolute 2^-21
inside; pow inherited from exp2(y log2 x); inversesqrt 2 ULP; sqrt inherited from
1/inversesqrt; functions defined by an equation inherit its precision; trig undefined.
(From ../shared/TECHNIQUES.md "Precision".)
"""
from __future__ import annotations

import numpy as np

from shadergen.parity import EXACT, LN2, UNDEFINED, Bound, inherited, refract_bound, ulp

SPEC = "glsl"        # the name target.toml's precision_spec uses
TITLE = "GLSL"       # docs/precision.md: the "GLSL bound" column

# GLSL promises nothing for trig: the measured figures are the budget a template must carry.
UNDEFINED_NOTE = (
    "GLSL specifies no precision (s4.7.1: 'undefined'); the figure is llvmpipe's, and the "
    "absolute error column is what a technique's tolerance must budget for on GLSL. The layer "
    "adds no wrapper: a portable replacement would be slower everywhere for no gain on GPUs, "
    "whose trig is no better specified. (tan's absolute error near its poles, where the "
    "value is huge, says nothing about its accuracy.)")


def _log_bound(ref_fn):
    """GLSL log/log2: 3 ULP outside [0.5, 2]; inside, absolute 2^-21 (in ULPs of the result)."""
    def bound(a, b, c):
        inside = (a >= 0.5) & (a <= 2.0)
        return np.where(inside, 2.0 ** -21 / ulp(ref_fn(a)), 3.0)
    return bound


def _pow_bound(a, b, c):
    """pow inherits exp2(y log2 x): exp2 of t = y log2 x is (3 + 2|t|) ULP; t carries y times
    log2's error (3 ULP, or 2^-21 absolute in [0.5, 2]) plus its own rounding, and an absolute
    error d in t is a relative error d ln 2 of the result, i.e. d ln2 2^24 ULP at most."""
    with np.errstate(all="ignore"):
        l2 = np.log2(a)
        t = b * l2
        dlog = np.where((a >= 0.5) & (a <= 2.0), 2.0 ** -21, 3.0 * ulp(l2))
        dt = np.abs(b) * dlog + 0.5 * ulp(t)
        return 3.0 + 2.0 * np.abs(t) + dt * LN2 * 2.0 ** 24


_EXP = Bound("(3 + 2|x|) ULP", lambda a, b, c: 3 + 2 * np.abs(a))

BOUNDS: dict[str, Bound] = {
    "abs": EXACT, "sign": EXACT, "floor": EXACT, "ceil": EXACT, "trunc": EXACT,
    "fract": inherited(0.5, "x - floor(x)"),
    "saturate": EXACT, "min": EXACT, "max": EXACT, "clamp": EXACT, "step": EXACT,
    "mod": inherited(2, "x - y floor(x/y): y q and - round once each"),
    "mix": inherited(3, "x(1-a) + y a, or x + (y-x) a as Mesa may lower it"),
    "smoothstep": inherited(16, "t = (x-e0)/(e1-e0) to 3.5 ULP, times |d/dt| <= 1.5, "
                                "+ roundings"),
    "sqrt": inherited(4.5, "1/inversesqrt(x): 2 + 2.5"),
    "inversesqrt": Bound.fixed(2),
    "exp": _EXP,
    "exp2": _EXP,
    "log": Bound("3 ULP; 2^-21 abs in [0.5, 2]", _log_bound(np.log)),
    "log2": Bound("3 ULP; 2^-21 abs in [0.5, 2]", _log_bound(np.log2)),
    "pow": Bound("inherited: exp2(y log2 x)", _pow_bound),
    "sin": UNDEFINED, "cos": UNDEFINED, "tan": UNDEFINED, "asin": UNDEFINED,
    "acos": UNDEFINED, "atan": UNDEFINED, "atan2": UNDEFINED,
    "dot": inherited(3, "gamma_3: 3 roundings of sum |a_i b_i|"),
    "cross": inherited(2, "a_y b_z - a_z b_y, ..."),
    "length": inherited(6, "sqrt(dot): dot 1.5 -> 0.75, + sqrt (4.5)"),
    "distance": inherited(6, "length(p0 - p1)"),
    "normalize": inherited(4, "x inversesqrt(dot): 0.75 + 2 + 0.5"),
    "safe_normalize": inherited(4, "x inversesqrt(dot): 0.75 + 2 + 0.5, above 1e-12; else 0 (guards.j2)"),
    "reflect": inherited(5, "I - 2 dot(N, I) N: dot 1.5, x2N 3, + 2 roundings"),
    "refract": Bound("inherited: 6 + 2 eta^2 / sqrt(k) ULP", refract_bound),
}
