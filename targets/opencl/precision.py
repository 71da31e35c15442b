"""OpenCL C's precision promises for the builtins of the dialect (shadergen/parity.py
BUILTINS), float32: OpenCL C 1.2 s7.4 table 7.1, full profile; and where the opencl target's
runtime (PoCL) is known to exceed them.

sqrt 3; rsqrt 2; exp/exp2/log/log2 3; pow/powr 16; sin/cos 4; tan 5; asin/acos 4; atan 5;
atan2 6 ULP; floor/ceil/trunc/fabs/fmin/fmax exact. Builtins the prelude defines by GLSL's
formulas (sg_mix, sg_smoothstep, sg_length, ...) inherit the formula's precision.
"""
from __future__ import annotations

from shadergen.parity import EXACT, Bound, inherited, refract_bound

SPEC = "opencl"      # the name target.toml's precision_spec uses
TITLE = "OpenCL"     # docs/precision.md: the "OpenCL bound" column

BOUNDS: dict[str, Bound] = {
    "abs": EXACT, "sign": EXACT, "floor": EXACT, "ceil": EXACT, "trunc": EXACT,
    "fract": inherited(0.5, "x - floor(x) (sg_fract)"),
    "saturate": EXACT, "min": EXACT, "max": EXACT, "clamp": EXACT, "step": EXACT,
    "mod": inherited(2, "x - y floor(x/y) (prelude macro)"),
    "mix": inherited(3, "x(1-a) + y a (sg_mix)"),
    "smoothstep": inherited(16, "the GLSL formula (sg_smoothstep); OpenCL's own: 1e-5 abs"),
    "sqrt": Bound.fixed(3),
    "inversesqrt": Bound.fixed(2, "2 ULP (rsqrt)"),
    "exp": Bound.fixed(3), "exp2": Bound.fixed(3), "log": Bound.fixed(3),
    "log2": Bound.fixed(3),
    "pow": Bound.fixed(16, "16 ULP (powr)"),
    "sin": Bound.fixed(4), "cos": Bound.fixed(4), "tan": Bound.fixed(5),
    "asin": Bound.fixed(4), "acos": Bound.fixed(4), "atan": Bound.fixed(5),
    "atan2": Bound.fixed(6),
    "dot": inherited(3, "gamma_3: 3 roundings of sum |a_i b_i|"),
    "cross": inherited(2, "a_y b_z - a_z b_y, ..."),
    "length": inherited(5, "sqrt(dot): dot 1.5 -> 0.75, + sqrt (3) (sg_length)"),
    "distance": inherited(5, "length(p0 - p1) (sg_distance)"),
    "normalize": inherited(4, "x rsqrt(dot): 0.75 + 2 + 0.5 (sg_normalize)"),
    "safe_normalize": inherited(4, "x rsqrt(dot): 0.75 + 2 + 0.5 (sg_normalize), above 1e-12; else 0 (guards.j2)"),
    "reflect": inherited(5, "I - 2 dot(N, I) N (prelude macro)"),
    "refract": Bound("inherited: 6 + 2 eta^2 / sqrt(k) ULP (prelude)", refract_bound),
}

# ---- deviations of this target's runtime, and what the layer does about them -------------
_POCL_VECTOR_TRIG = (
    "PoCL's float4 sin/cos/tan (SLEEF) switch the whole vector to the huge-argument reduction "
    "when one lane has |x| >= ~1e20, and then return garbage for tiny lanes (sin(1e-30) = "
    "0.0099, cos(FLT_MIN) = 0.99997); scalar calls and vectors without a huge lane are "
    "correct. Shading angles are far below 1e20, so the layer only records it: the worst "
    "case is an input grid that mixes 1e20 and 1e-30 in one vec4.")
# (builtin, form) -> why it exceeds its bound and what the layer does about it
DEVIATIONS: dict[tuple[str, str], str] = {
    ("sin", "vec4"): _POCL_VECTOR_TRIG,
    ("cos", "vec4"): _POCL_VECTOR_TRIG,
    ("tan", "vec4"): _POCL_VECTOR_TRIG,
}
