"""The builtin parity suite: every builtin of the technique dialect, executed on every backend
over a grid of inputs (edge values included), compared with numpy float64 in ULP.

One table, BUILTINS, is the dialect's list of math builtins (docs/templates.md points here):
its call spelled in the dialect, its float64 reference written from the defining formula or
the mathematical function, and the inputs where the specifications define a result. Each group
of same-shaped builtins is one generated source per target (rows = builtins, columns =
inputs), rendered through the target layer like any technique, so the suite measures exactly
what templates get.

Bounds (float32) are what a specification promises, declared by the target folder that
brings it: targets/<t>/precision.py (SPEC, TITLE, BOUNDS: builtin name -> Bound), selected by
each target's `precision_spec` (GLSL 4.50 s4.7.1 in targets/glsl/, which GLSL ES inherits;
OpenCL C 1.2 s7.4 in targets/opencl/). So a new specification is a new folder's table, and a
Builtin's bounds are keyed by specification (Builtin.bounds). A target's known deviations
from its bound (a runtime's bug the layer records) are that file's DEVIATIONS.

Error measure: |result - reference| in ULPs of float32 at a *scale*: the reference itself
for functions, the magnitude of the terms for those defined by a sum (dot, cross, mix,
reflect, mod), since cancellation makes a small result's own ULP meaningless there. Both
specifications allow denormals to flush to zero: an error of at most FLT_MIN, or a result
matching the reference of the flushed inputs, counts as exact. Inputs where a specification
leaves the result undefined (at the inputs or at their flushed values) are not scored.
Component-wise builtins run twice, as vec4 calls and as scalar calls; a row reports the worse.
"""
from __future__ import annotations

import functools
import math
import re
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

FLT_MIN = float(np.finfo(np.float32).tiny)
FLT_MAX = float(np.finfo(np.float32).max)
INF = math.inf
LN2 = math.log(2.0)
WIDTH = 1024                     # pixels per row of a parity source (x4 lanes when scalar)


def f32(x) -> np.ndarray:
    return np.asarray(x, np.float64).astype(np.float32)


def ulp(scale) -> np.ndarray:
    """The float32 ULP at |scale| (smallest denormal at 0, 2^104 beyond FLT_MAX)."""
    s = np.minimum(np.abs(np.asarray(scale, np.float64)), FLT_MAX)
    with np.errstate(all="ignore"):
        sp = np.spacing(s.astype(np.float32)).astype(np.float64)
    return np.where(s >= FLT_MAX, 2.0 ** 104, sp)      # spacing(FLT_MAX) itself is inf


# ---- input values --------------------------------------------------------------------------
_rng_seed = 20261214
EDGE = [0.0, -0.0, 1.0, -1.0, 0.5, -0.5, 2.0, -2.0, 3.0, 10.0, -10.0, 1e-7, -1e-7,
        1e-39, -1e-39, 2.0 ** -149, FLT_MIN, 1e7, -1e7, 16777217.0, 1e20, -1e20, 1e30,
        FLT_MAX, -FLT_MAX, INF, -INF, math.pi, -math.pi, math.pi / 2, 0.1, 0.3]


def _random(n: int, lo: float, hi: float, log: bool, salt: int) -> list[float]:
    rng = np.random.default_rng(_rng_seed + salt)
    if log:
        mag = np.exp(rng.uniform(math.log(lo), math.log(hi), n))
        return list(mag * rng.choice([-1.0, 1.0], n))
    return list(rng.uniform(lo, hi, n))


def values(n_random: int = 200, salt: int = 0, lo=1e-6, hi=1e6) -> list[float]:
    """Edge values plus seeded random ones, log-uniform over ±[lo, hi] and uniform on [-4, 4]."""
    return EDGE + _random(n_random // 2, lo, hi, True, salt) + \
        _random(n_random - n_random // 2, -4.0, 4.0, False, salt + 1)


def grid(*axes: list[float]) -> list[np.ndarray]:
    """The Cartesian product of the axes, as float32-rounded float64 arrays."""
    mesh = np.meshgrid(*[f32(a) for a in axes], indexing="ij")
    return [m.ravel().astype(np.float64) for m in mesh]


# ---- bounds --------------------------------------------------------------------------------
@dataclass(frozen=True)
class Bound:
    """What a specification promises: `ulp(a, b, c)` -> ULPs (of the row's scale) per input,
    or None where it promises nothing (result precision undefined)."""

    text: str
    ulp: Callable | None = None

    @staticmethod
    def fixed(n: float, text: str | None = None) -> "Bound":
        return Bound(text or (f"{n:g} ULP" if n else "exact"), lambda *args: np.float64(n))


UNDEFINED = Bound("undefined")
EXACT = Bound.fixed(0)


def inherited(n_ulp: float, what: str) -> Bound:
    """The bound of a builtin defined by an equation: what its formula's roundings give."""
    return Bound(f"{n_ulp:g} ULP, inherited: {what}", lambda *args: np.float64(n_ulp))


@dataclass(frozen=True)
class Spec:
    """A specification's precision promises: targets/<t>/precision.py (SPEC, TITLE, BOUNDS,
    UNDEFINED_NOTE), for every target whose target.toml says `precision_spec = SPEC`."""

    name: str
    title: str                     # its column in docs/precision.md: "<title> bound"
    bounds: dict[str, Bound]       # builtin name -> bound
    undefined_note: str = ""       # why it leaves builtins undefined, and what that means


@functools.cache
def specs() -> dict[str, Spec]:
    """Every specification a target folder declares (precision.py with SPEC), by name."""
    import importlib
    from .resources import subfolders, targets_root
    found: dict[str, Spec] = {}
    for folder in subfolders(targets_root()):
        if not (folder / "precision.py").is_file():
            continue
        m = importlib.import_module(f"shadergen.targets.{folder.name}.precision")
        if not hasattr(m, "SPEC"):
            continue
        if m.SPEC in found:
            raise ValueError(f"precision spec {m.SPEC!r} is declared twice (targets/"
                             f"{folder.name}/precision.py)")
        found[m.SPEC] = Spec(m.SPEC, m.TITLE, dict(m.BOUNDS), getattr(m, "UNDEFINED_NOTE", ""))
    return dict(sorted(found.items()))


def refract_bound(i, n, eta):
    """k = 1 - eta^2 (1 - d^2) carries ~4 ULP(1) eta^2 of error (d to 1.5 ULP, squared,
    scaled); sqrt(k) turns it into 2 eta^2 / sqrt(k) ULP; 6 ULP for the rest of the formula."""
    d = _dot(n, i)
    k = 1.0 - eta * eta * (1.0 - d * d)
    return 6.0 + 2.0 * eta * eta / np.sqrt(np.abs(k))


# ---- the dialect's builtins -----------------------------------------------------------------
@dataclass(frozen=True)
class Builtin:
    name: str
    call: str                     # the dialect expression, in a, b, c
    shape: str                    # "s1" "s2" "s3": component-wise on vec4; "v": vec3 (geometric)
    ref: Callable                 # float64 reference (a, b, c) -> result (vec3 results: (n, 3))
    inputs: Callable              # () -> (a, b, c) float64 arrays (vec3 inputs: (n, 3))
    scale: Callable | None = None     # (a, b, c, ref) -> scale the ULP is measured at
    alternatives: Callable | None = None   # (a, b, c) -> other acceptable references
    domain: str = "all finite and infinite inputs"
    out: int = 1                  # result components (geometric builtins: 1 or 3)
    keep: Callable | None = None  # (a, b, c) -> where the result is specified (the domain)
    abs_where: str = ""           # "angles": the absolute-error figure covers |x| <= 100 only

    def __post_init__(self):
        if isinstance(self.inputs, tuple):          # _filtered(inputs, keep)
            object.__setattr__(self, "keep", self.inputs[1])
            object.__setattr__(self, "inputs", self.inputs[0])

    @property
    def bounds(self) -> dict[str, Bound]:
        """Specification name (target.toml `precision_spec`) -> the bound it promises here."""
        return {name: spec.bounds[self.name] for name, spec in specs().items()}

    def reference(self, a, b, c) -> np.ndarray:
        """The float64 reference, NaN outside the domain (so flushed inputs that leave the
        domain are not scored either)."""
        with np.errstate(all="ignore"):
            r = np.asarray(self.ref(a, b, c), np.float64)
            if self.keep is not None:
                m = np.asarray(self.keep(a, b, c), bool)
                r = np.where(m if r.ndim == 1 else m[:, None], r, np.nan)
        return r

    def make_inputs(self):
        a, b, c = self.inputs()
        if self.keep is not None:
            with np.errstate(all="ignore"):
                m = self.keep(a, b, c)
            a, b, c = a[m], b[m], c[m]
        return a, b, c


def _s(n=1, **kw):
    """Inputs of a component-wise builtin: an n-ary grid of values()."""
    def make():
        axes = [values(**kw)] if n == 1 else [values(n_random={2: 40, 3: 8}[n], salt=i)
                                              [: {2: 70, 3: 20}[n]] for i in range(n)]
        g = grid(*axes)
        return g + [np.zeros_like(g[0])] * (3 - n)
    return make


def _filtered(make, keep):
    """Inputs of `make` on the domain keep(a, b, c): the pair becomes Builtin.inputs/.keep."""
    return (make, keep)


def _mod_ref(a, b, c):
    return a - b * np.floor(a / b)


def _mod_alternatives(a, b, c):
    # x/y is rounded (2.5 ULP in GLSL; even correctly rounded it may reach the integer):
    # within 4 float32 ULP of an integer quotient floor() may land one off, so there
    # x - y (floor(x/y) +- 1) is acceptable too; elsewhere nothing else is.
    q = a / b
    near = np.abs(q - np.round(q)) <= 4 * ulp(q)
    fq = np.floor(q)
    return [np.where(near, a - b * (fq - 1), np.nan), np.where(near, a - b * (fq + 1), np.nan)]


def _smoothstep_ref(a, b, c):
    t = np.clip((c - a) / (b - a), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def _vec3_inputs(n: int, unit: bool, salt: int):
    rng = np.random.default_rng(_rng_seed + 100 + salt)
    v = rng.normal(size=(n, 3)) * np.exp(rng.uniform(-6, 6, (n, 1)))
    edge = np.array([[0, 0, 0], [1, 0, 0], [0, -1, 0], [1e20, 1e20, 0], [1e-20, 0, 0],
                     [3, 4, 12], [-0.0, 0, 1], [1e-39, 0, 0], [1e18, 1, 1]], np.float64)
    v = np.vstack([edge, v])
    if unit:
        v = v[np.linalg.norm(v, axis=1) > 1e-12]
        v = v / np.linalg.norm(v, axis=1, keepdims=True)
    return f32(v).astype(np.float64)


def _geom(unit_a=False, unit_b=False, eta=False, n=800):
    def make():
        a = _vec3_inputs(n, unit_a, 0)
        b = _vec3_inputs(n, unit_b, 1)
        m = min(len(a), len(b))
        a, b = a[:m], b[:m]
        c = f32(np.random.default_rng(_rng_seed + 7).uniform(0.5, 2.0, m) if eta
                else np.zeros(m)).astype(np.float64)
        return a, b, c
    return make


def _with_degenerate(make):
    """`make`'s vec3 inputs plus the degenerate ones a G-buffer holds: zero, float32
    denormals, vectors whose square underflows, just either side of |x| = 1e-6."""
    def more():
        a, b, c = make()
        extra = np.array([[0, 0, 0], [1e-40, 0, 0], [1e-40, -1e-40, 1e-40],
                          [2e-38, -2e-38, 2e-38], [3e-7, 0, 0], [2e-6, 0, 0],
                          [0, 1e-6 * 0.99, 0], [0, 0, 1e-6 * 1.01]], np.float64)
        extra = f32(extra).astype(np.float64)
        return (np.concatenate([a, extra]), np.concatenate([b, extra]),
                np.concatenate([c, np.zeros(len(extra))]))
    return more


def _dot(a, b):
    return np.sum(a * b, axis=-1)


def _refract_ref(i, n, eta):
    d = _dot(n, i)
    k = 1.0 - eta * eta * (1.0 - d * d)
    r = eta[:, None] * i - (eta * d + np.sqrt(np.maximum(k, 0.0)))[:, None] * n
    return np.where((k < 0.0)[:, None], 0.0, r)


def _refract_keep(i, n, eta):
    d = _dot(n, i)
    k = 1.0 - eta * eta * (1.0 - d * d)
    return np.abs(k) > 1e-3          # sqrt(k) is ill-conditioned at total internal reflection


def _norm_inf(v):
    return np.max(np.abs(v), axis=-1)


_MAG = lambda a, b, c, r: np.maximum(np.abs(a), np.abs(b))   # noqa: E731
_POS = lambda a, b, c: a > 0                                    # noqa: E731

BUILTINS: list[Builtin] = [
    # exact in both languages
    Builtin("abs", "abs(a)", "s1", lambda a, b, c: np.abs(a), _s()),
    Builtin("sign", "sign(a)", "s1", lambda a, b, c: np.sign(a), _s()),
    Builtin("floor", "floor(a)", "s1", lambda a, b, c: np.floor(a), _s()),
    Builtin("ceil", "ceil(a)", "s1", lambda a, b, c: np.ceil(a), _s()),
    Builtin("trunc", "trunc(a)", "s1", lambda a, b, c: np.trunc(a), _s()),
    Builtin("fract", "fract(a)", "s1", lambda a, b, c: a - np.floor(a),
            _filtered(_s(), lambda a, b, c: np.isfinite(a)), domain="finite x"),
    Builtin("saturate", "saturate(a)", "s1", lambda a, b, c: np.clip(a, 0.0, 1.0), _s()),
    Builtin("min", "min(a, b)", "s2", lambda a, b, c: np.minimum(a, b), _s(2)),
    Builtin("max", "max(a, b)", "s2", lambda a, b, c: np.maximum(a, b), _s(2)),
    Builtin("clamp", "clamp(a, b, c)", "s3", lambda a, b, c: np.minimum(np.maximum(a, b), c),
            _filtered(_s(3), lambda a, b, c: b <= c), domain="lo <= hi"),
    Builtin("step", "step(a, b)", "s2", lambda a, b, c: np.where(b < a, 0.0, 1.0), _s(2)),
    # defined by an equation: precision inherited
    Builtin("mod", "mod(a, b)", "s2", _mod_ref,
            _filtered(_s(2), lambda a, b, c: np.isfinite(a) & np.isfinite(b) & (b != 0)
                      & (np.abs(a / b) < 2.0 ** 22) & ((np.abs(a / b) >= FLT_MIN) | (a == 0))),
            scale=_MAG, alternatives=_mod_alternatives,
            domain="finite, y != 0, FLT_MIN <= |x/y| < 2^22 (a denormal quotient may flush "
                   "to 0, losing floor's -1; beyond 2^22 floor(x/y) has no fraction left)"),
    Builtin("mix", "mix(a, b, c)", "s3", lambda a, b, c: a * (1.0 - c) + b * c,
            _filtered(_s(3), lambda a, b, c: np.isfinite(a) & np.isfinite(b)
                      & (c >= 0) & (c <= 1)),
            scale=_MAG, domain="finite x, y; a in [0, 1]"),
    Builtin("smoothstep", "smoothstep(a, b, c)", "s3", _smoothstep_ref,
            _filtered(_s(3), lambda a, b, c: (a < b) & np.isfinite(b - a) & np.isfinite(c)
                      & ((b - a) > 1e-3 * np.maximum(np.abs(a), np.abs(b)))),
            scale=lambda a, b, c, r: np.float64(1.0),
            domain="e0 < e1 finite (e1 - e0 > 1e-3 |e|: the quotient is well conditioned)"),
    # transcendental
    Builtin("sqrt", "sqrt(a)", "s1", lambda a, b, c: np.sqrt(a),
            _filtered(_s(), lambda a, b, c: a >= 0), domain="x >= 0"),
    Builtin("inversesqrt", "inversesqrt(a)", "s1", lambda a, b, c: 1.0 / np.sqrt(a),
            _filtered(_s(), _POS), domain="x > 0"),
    Builtin("exp", "exp(a)", "s1", lambda a, b, c: np.exp(a), _s()),
    Builtin("exp2", "exp2(a)", "s1", lambda a, b, c: np.exp2(a), _s()),
    Builtin("log", "log(a)", "s1", lambda a, b, c: np.log(a), _filtered(_s(), _POS),
            domain="x > 0"),
    Builtin("log2", "log2(a)", "s1", lambda a, b, c: np.log2(a), _filtered(_s(), _POS),
            domain="x > 0"),
    Builtin("pow", "pow(a, b)", "s2", lambda a, b, c: np.power(a, b),
            _filtered(_s(2), lambda a, b, c: ((a > 0) | ((a == 0) & (b > 0)))
                      & np.isfinite(a) & np.isfinite(b)
                      & ((a == 0) | (np.abs(b * np.log2(a)) < 126))),
            domain="finite; x > 0, or x = 0 and y > 0 (GLSL: undefined otherwise); "
                   "|y log2 x| < 126: a factor 4 inside the normal range, where exp2's "
                   "(3 + 2|t|) ULP may not overflow or go denormal"),
    Builtin("sin", "sin(a)", "s1", lambda a, b, c: np.sin(a), abs_where="angles",
            inputs=_filtered(_s(), lambda a, b, c: np.isfinite(a)), domain="finite x"),
    Builtin("cos", "cos(a)", "s1", lambda a, b, c: np.cos(a), abs_where="angles",
            inputs=_filtered(_s(), lambda a, b, c: np.isfinite(a)), domain="finite x"),
    Builtin("tan", "tan(a)", "s1", lambda a, b, c: np.tan(a), abs_where="angles",
            inputs=_filtered(_s(), lambda a, b, c: np.isfinite(a)), domain="finite x"),
    Builtin("asin", "asin(a)", "s1", lambda a, b, c: np.arcsin(a),
            _filtered(_s(), lambda a, b, c: np.abs(a) <= 1), domain="|x| <= 1"),
    Builtin("acos", "acos(a)", "s1", lambda a, b, c: np.arccos(a),
            _filtered(_s(), lambda a, b, c: np.abs(a) <= 1), domain="|x| <= 1"),
    Builtin("atan", "atan(a)", "s1", lambda a, b, c: np.arctan(a), _s()),
    Builtin("atan2", "atan2(a, b)", "s2", lambda a, b, c: np.arctan2(a, b),
            _filtered(_s(2), lambda a, b, c: (a != 0) | (b != 0)),
            domain="not both 0 (GLSL: undefined there)"),
    # geometric (vec3)
    Builtin("dot", "dot(a, b)", "v", lambda a, b, c: _dot(a, b),
            _filtered(_geom(), lambda a, b, c: 3 * _norm_inf(a) * _norm_inf(b) < FLT_MAX),
            scale=lambda a, b, c, r: _dot(np.abs(a), np.abs(b)),
            domain="vec3, 3 |a| |b| < FLT_MAX"),
    Builtin("cross", "cross(a, b)", "v", lambda a, b, c: np.cross(a, b),
            _filtered(_geom(), lambda a, b, c: 2 * _norm_inf(a) * _norm_inf(b) < FLT_MAX),
            scale=lambda a, b, c, r: _norm_inf(a) * _norm_inf(b), out=3,
            domain="vec3, 2 |a| |b| < FLT_MAX"),
    Builtin("length", "length(a)", "v", lambda a, b, c: np.sqrt(_dot(a, a)),
            _filtered(_geom(), lambda a, b, c: (_dot(a, a) < FLT_MAX) & (_dot(a, a) >= FLT_MIN)),
            domain="vec3, FLT_MIN <= dot(x, x) < FLT_MAX (the formula over/underflows "
                   "outside, on every target)"),
    Builtin("distance", "distance(a, b)", "v", lambda a, b, c: np.sqrt(_dot(a - b, a - b)),
            _filtered(_geom(), lambda a, b, c: (_dot(a - b, a - b) < FLT_MAX)
                      & (_dot(a - b, a - b) >= FLT_MIN)),
            domain="vec3, FLT_MIN <= |p0 - p1|^2 < FLT_MAX"),
    Builtin("normalize", "normalize(a)", "v",
            lambda a, b, c: a / np.sqrt(_dot(a, a))[:, None],
            _filtered(_geom(), lambda a, b, c: (_dot(a, a) < FLT_MAX) & (_dot(a, a) > FLT_MIN)),
            scale=lambda a, b, c, r: np.float64(1.0), out=3,
            domain="vec3, FLT_MIN < dot(x, x) < FLT_MAX (zero: NaN on every target)"),
    # the guarded form (targets/_shared/guards.j2): normalize's formula, zero for
    # |x|^2 <= 1e-12; inputs within 1e-5 of that threshold (where float32's dot and the
    # float64 one may fall on either side) are not scored
    Builtin("safe_normalize", "safe_normalize(a)", "v",
            lambda a, b, c: np.where((_dot(a, a) > 1e-12)[:, None],
                                     a / np.sqrt(np.maximum(_dot(a, a), 1e-300))[:, None], 0.0),
            _filtered(_with_degenerate(_geom()), lambda a, b, c: (_dot(a, a) < FLT_MAX)
                      & (np.abs(_dot(a, a) / 1e-12 - 1.0) > 1e-5)),
            scale=lambda a, b, c, r: np.float64(1.0), out=3,
            domain="vec3, dot(x, x) < FLT_MAX (|x|^2 <= 1e-12: zero on every target)"),
    Builtin("reflect", "reflect(a, b)", "v",
            lambda a, b, c: a - 2.0 * _dot(b, a)[:, None] * b, _geom(unit_a=True, unit_b=True),
            scale=lambda a, b, c, r: np.float64(1.0), out=3, domain="unit I, N"),
    Builtin("refract", "refract(a, b, c)", "v", _refract_ref,
            _filtered(_geom(unit_a=True, unit_b=True, eta=True), _refract_keep),
            scale=lambda a, b, c, r: np.float64(1.0), out=3,
            domain="unit I, N; eta in [0.5, 2]; |k| > 1e-3 (sqrt(k) ill-conditioned at TIR)"),
]

BY_NAME = {b.name: b for b in BUILTINS}

# Builtins of the dialect that are not math on floats and are checked by the semantics tests
# (tests/test_target_semantics.py) instead: textures, derivatives, integer ops, conditionals.
NON_NUMERIC = ("split_hi", "fetch", "sample_linear", "texture_size", "ddx", "ddy", "select", "lessThan",
               "lessThanEqual", "greaterThan", "greaterThanEqual", "equal", "notEqual",
               "any", "all", "iabs", "imin", "imax", "iclamp", "idiv", "imod", "to_vec2",
               "to_vec3", "to_vec4", "to_ivec2", "to_ivec3", "to_ivec4", "float", "int")


# ---- running ---------------------------------------------------------------------------------
@dataclass
class Row:
    builtin: Builtin
    n: int = 0                                   # inputs scored
    max_ulp: dict[str, float] = field(default_factory=dict)      # target -> max ULP
    max_abs: dict[str, float] = field(default_factory=dict)      # target -> max |r - ref|
    by_form: dict[str, dict] = field(default_factory=dict)       # target -> {form: max ULP}
    over_by_form: dict[str, dict] = field(default_factory=dict)  # target -> {form: count}
    worst: dict[str, tuple] = field(default_factory=dict)        # target -> (a, b, c, r, ref)
    over: dict[str, int] = field(default_factory=dict)           # target -> inputs over bound
    flushes: dict[str, bool] = field(default_factory=dict)       # target flushed a denormal
    skipped: dict[str, str] = field(default_factory=dict)        # target -> why not run


def _layout(b: Builtin, a, bb, c):
    """Pack one builtin's inputs into a texture row: 4 lanes per texel (component-wise) or a
    vec3 per texel (geometric); returns (rows for A, B, C) each (W, 4)."""
    n = len(a)
    rows = []
    for arr in (a, bb, c):
        t = np.zeros((WIDTH, 4), np.float32)
        if b.shape == "v":
            if arr.ndim == 2:
                t[:n, :3] = arr
            else:
                t[:n, 0] = arr
        else:
            t.reshape(-1)[:n] = arr
        rows.append(t)
    return rows


def capacity(b: Builtin) -> int:
    return WIDTH if b.shape == "v" else 4 * WIDTH


_ARG = re.compile(r"\b([abc])\b")


def scalar_call(call: str, lane: str) -> str:
    """`pow(a, b)` -> `pow(a.x, b.x)`: the scalar form on one lane of the vec4 inputs."""
    return _ARG.sub(lambda m: f"{m.group(1)}.{lane}", call)


def group_body(group: list[Builtin], scalar: bool = False) -> str:
    """The dialect body computing row k's builtin on that row's inputs: component-wise
    builtins as one vec4 call, or (scalar) as four scalar calls, one per lane."""
    geom = group[0].shape == "v"
    lines = ["vec4 A4 = fetch(pa, sg_pixel);", "vec4 B4 = fetch(pb, sg_pixel);",
             "vec4 C4 = fetch(pc, sg_pixel);"]
    if geom:
        lines += ["vec3 a = A4.xyz;", "vec3 b = B4.xyz;", "float c = C4.x;"]
    else:
        lines += ["vec4 a = A4;", "vec4 b = B4;", "vec4 c = C4;"]
    lines.append("vec4 r = vec4(0.0);")
    for k, b in enumerate(group):
        kw = "if" if k == 0 else "} else if"
        if not geom:
            res = ("vec4(" + ", ".join(scalar_call(b.call, ln) for ln in "xyzw") + ")"
                   if scalar else b.call)
        elif b.out == 3:
            res = f"vec4({b.call}, 0.0)"
        else:
            res = f"vec4({b.call})"
        lines.append(f"{kw} (sg_pixel.y == {k}) {{")
        lines.append(f"    r = {res};")
    lines.append("}")
    lines.append("sg_out_r = r;")
    return "\n".join(lines)


def groups(builtins: list[Builtin] | None = None) -> list[list[Builtin]]:
    out: dict[str, list[Builtin]] = {}
    for b in builtins or BUILTINS:
        out.setdefault(b.shape if b.shape == "v" else "s", []).append(b)
    return list(out.values())


def _flush(x):
    x = np.asarray(x, np.float64)
    return np.where(np.abs(x) < FLT_MIN, 0.0 * x, x)


def score(b: Builtin, a, bb, c, r):
    """Per input: ULP error at the row's scale (inf for a wrong inf/NaN), whether it was
    scored (reference defined), whether the result is a flushed denormal, and the absolute
    error (both errors against the closest acceptable reference)."""
    with np.errstate(all="ignore"):
        ref = b.reference(a, bb, c)
        refs = [ref, b.reference(_flush(a), _flush(bb), _flush(c))]
        if b.alternatives:
            refs += [np.asarray(x, np.float64) for x in b.alternatives(a, bb, c)]
        r = np.asarray(r, np.float64)
        if b.scale is None:
            scale = np.abs(ref)
        else:
            scale = np.broadcast_to(np.asarray(b.scale(a, bb, c, ref), np.float64),
                                    ref.shape[:1])
        if ref.ndim == 2:
            scale = scale if np.ndim(scale) else np.full(len(ref), scale)
            scale = np.maximum(scale, _norm_inf(np.abs(ref))) if b.scale is None else scale
        u = ulp(scale)
        if ref.ndim == 2:
            u = u[:, None]
        best = np.full(r.shape, np.inf)
        best_abs = np.full(r.shape, np.inf)
        for x in refs:
            best_abs = np.minimum(best_abs, np.nan_to_num(np.abs(r - x), nan=np.inf))
            # exact: equal to the reference or to its float32 rounding (overflow to inf
            # included); within FLT_MIN: a denormal flushed anywhere in the computation
            e = np.where(np.abs(r - x) <= FLT_MIN, 0.0, np.abs(r - x) / u)
            same = (r == x) | (r == f32(x))
            e = np.where(same, 0.0, e)
            e = np.where(np.isfinite(r) | same, e, np.inf)
            best = np.minimum(best, np.nan_to_num(e, nan=np.inf))
        flushed = (r == 0) & (np.abs(ref) < FLT_MIN) & (ref != 0)
        # undefined where the reference is NaN, at the inputs or at their flushed values
        defined = ~np.isnan(ref) & ~np.isnan(refs[1])
        if ref.ndim == 2:
            best, defined, flushed = best.max(1), defined.all(1), flushed.any(1)
            best_abs = best_abs.max(1)
    return best, defined, flushed, best_abs


def _execute(target, group: list[Builtin], data, scalar: bool = False):
    """Run one group's source on `target`; returns (H, W, 4) float32 outputs."""
    from .render import render_source
    from .runners import get_runner
    from .runners.base import RunRequest
    tex = {name: np.stack([d[i] for d in data]) for i, name in enumerate(("pa", "pb", "pc"))}
    src = render_source(target, group_body(group, scalar), "sg_parity", textures=list(tex),
                        outputs=["r"], header="shadergen builtin parity suite")
    runner = get_runner(target.runner)
    req = RunRequest(src, "sg_parity", (WIDTH, len(group)), tex, outputs=["r"],
                     options=list(target.options.get("build_options", [])), stage=target.stage)
    return runner.run(req)["r"], runner.describe()


def run_suite(target_names: list[str] | None = None, builtins: list[str] | None = None,
              override: dict | None = None) -> tuple[list[Row], dict[str, str]]:
    """Execute every builtin (or the named ones) on every runnable target; returns rows and
    target -> device (or 'skipped: why'). `override` maps a target name to a Target object
    to run instead (the tests plant wrong mappings that way)."""
    from .runners import BackendUnavailable
    from .target import targets
    tobj = {**targets(), **(override or {})}
    tnames = target_names or sorted(targets())
    chosen = [BY_NAME[n] for n in builtins] if builtins else None
    rows, devices = [], {}
    for group in groups(chosen):
        inputs = []
        for b in group:
            a, bb, c = b.make_inputs()
            n = min(len(a), capacity(b))
            inputs.append((a[:n], bb[:n], c[:n]))
        data = [_layout(b, *x) for b, x in zip(group, inputs)]
        outs = {}       # target -> [output of each form]: vec4 calls, and scalar calls
        forms = (False, True) if group[0].shape != "v" else (False,)
        for tn in tnames:
            try:
                outs[tn] = []
                for scalar in forms:
                    o, devices[tn] = _execute(tobj[tn], group, data, scalar)
                    outs[tn].append(o)
            except BackendUnavailable as e:
                del outs[tn]
                devices[tn] = f"skipped: {e}"
        for k, (b, (a, bb, c)) in enumerate(zip(group, inputs)):
            row = Row(b)
            for tn in tnames:
                if tn not in outs:
                    row.skipped[tn] = devices[tn]
                    continue
                n = len(a)
                scored = []
                for o in outs[tn]:
                    r = o[k, :n, :b.out] if b.shape == "v" else o[k].reshape(-1)[:n]
                    if b.shape == "v" and b.out == 1:
                        r = r[:, 0]
                    scored.append((r, *score(b, a, bb, c, r)))
                row.by_form[tn] = {
                    form: float(np.max(np.where(x[2], x[1], 0.0), initial=0.0))
                    for form, x in zip(("vec4", "scalar") if len(scored) > 1 else ("vec3",),
                                       scored)}
                # the worse of the forms, input by input (the same inputs either way)
                worst_form = np.argmax(np.stack([x[1] for x in scored]), axis=0)
                pick = lambda j: np.choose(worst_form, [x[j] for x in scored])  # noqa: E731
                r = scored[0][0] if len(scored) == 1 else pick(0)
                err, defined, flushed, ab = (pick(j) for j in (1, 2, 3, 4))
                flushed = np.any(np.stack([x[3] for x in scored]), axis=0)
                err = np.where(defined, err, 0.0)
                row.n = int(defined.sum())
                i = int(np.argmax(err))
                row.max_ulp[tn] = float(err[i])
                m = defined & np.isfinite(ab)
                if b.abs_where == "angles":
                    m &= np.abs(a) <= 100
                row.max_abs[tn] = float(ab[m].max()) if m.any() else 0.0
                row.worst[tn] = (a[i], bb[i], c[i], r[i],
                                 b.reference(a[i:i + 1], bb[i:i + 1], c[i:i + 1])[0])
                bound = _bound_for(b, tobj[tn])
                if bound.ulp is not None:
                    with np.errstate(all="ignore"):
                        lim = np.broadcast_to(np.asarray(bound.ulp(a, bb, c), np.float64),
                                              err.shape)
                    row.over[tn] = int(np.sum(defined & (err > lim)))
                    row.over_by_form[tn] = {form: int(np.sum(x[2] & (x[1] > lim)))
                                            for form, x in zip(row.by_form[tn], scored)}
                row.flushes[tn] = bool(flushed.any())
            rows.append(row)
    return rows, devices


def spec_of(target) -> Spec:
    """The specification whose precision binds the target's language (target.toml
    `precision_spec`)."""
    name = target.options["precision_spec"]
    if name not in specs():
        raise KeyError(f"target {target.name}: precision_spec {name!r} is declared by no "
                       f"targets/*/precision.py (have: {', '.join(specs())})")
    return specs()[name]


def _bound_for(b: Builtin, target) -> Bound:
    """The bound of the specification the target's language follows (target.toml)."""
    return spec_of(target).bounds[b.name]


# ---- deviations and what the layer does about them --------------------------------------------
def deviations(target) -> dict[tuple[str, str], str]:
    """(builtin, form) -> why the target exceeds its bound there and what the layer does
    about it: DEVIATIONS of the target's precision.py (its own folder's or an ancestor's)."""
    import importlib
    module = target.module("precision")
    return getattr(importlib.import_module(module), "DEVIATIONS", {}) if module else {}


def explanations(row: Row, target_name: str) -> list[str] | None:
    """The notes covering every form of row that exceeds its bound on target, or None
    when some form's excess is unexplained."""
    known = deviations(_target(target_name))
    out = []
    for form, n in row.over_by_form.get(target_name, {}).items():
        if n:
            why = known.get((row.builtin.name, form))
            if why is None:
                return None
            out.append(why)
    return out


def undefined_labels() -> dict[str, str]:
    """Spec name -> the label of its note on undefined precision ("U", then "U2", ...)."""
    named = [n for n, s in specs().items() if s.undefined_note]
    return {n: "U" if i == 0 else f"U{i + 1}" for i, n in enumerate(named)}


def status(row: Row, target_name: str) -> str:
    from .target import targets
    if target_name in row.skipped:
        return "skipped"
    bound = _bound_for(row.builtin, targets()[target_name])
    if bound.ulp is None:
        return "no bound"
    if row.over.get(target_name, 0) == 0:
        return "ok"
    return "explained" if explanations(row, target_name) else "VIOLATION"


def violations(rows: list[Row]) -> list[str]:
    """Entries over their bound with no explanation: what the parity test fails on."""
    out = []
    for r in rows:
        for tn in r.max_ulp:
            if status(r, tn) == "VIOLATION":
                a, b, c, got, ref = r.worst[tn]
                out.append(f"{r.builtin.name} on {tn}: {r.over[tn]} input(s) over "
                           f"{_bound_for(r.builtin, _target(tn)).text}; worst {r.max_ulp[tn]:.4g}"
                           f" ULP at a={a!r} b={b!r} c={c!r}: got {got!r}, reference {ref!r}")
    return out


def _target(name):
    from .target import targets
    return targets()[name]


def _cell(text: str) -> str:
    """A Markdown table cell: `|` inside it (|x|, |y log2 x|) must not end the cell."""
    return text.replace("|", "\\|")


def _fmt_ulp(x: float) -> str:
    if x == 0:
        return "0"
    if not math.isfinite(x) or x > 1e30:
        return "inf"
    return f"{x:.3g}"


# ---- measured conventions (textures, denormals) --------------------------------------------
def _run_body(target, body: str, textures: dict, size) -> np.ndarray:
    from .render import render_source
    from .runners import get_runner
    from .runners.base import RunRequest
    src = render_source(target, body, "sg_measure", textures=list(textures), outputs=["r"])
    req = RunRequest(src, "sg_measure", size, textures, outputs=["r"],
                     filters={n: "linear" for n in textures if n.startswith("lin")},
                     options=list(target.options.get("build_options", [])), stage=target.stage)
    return get_runner(target.runner).run(req)["r"]


def measure_bilinear(target, n: int = 4096, size: int = 16) -> dict:
    """Bilinear weight precision: sample ramps (texel value = its x / y index) at n random
    interior uvs; the exact bilinear result is then the texel-space coordinate u W - 0.5
    itself, so |sampled - exact| is the weight error, in units of one texel step."""
    rng = np.random.default_rng(_rng_seed + 9)
    uv = f32(rng.uniform(0.5 / size, 1 - 0.5 / size, (n, 2)))
    q = np.zeros((1, n, 4), np.float32)
    q[0, :, :2] = uv
    ramp = np.zeros((size, size, 4), np.float32)
    ramp[:, :, 0] = np.arange(size)[None, :]
    ramp[:, :, 1] = np.arange(size)[:, None]
    out = _run_body(target, "vec2 uv = fetch(q, sg_pixel).xy;\n"
                            "sg_out_r = sample_linear(lin_ramp, uv);",
                    {"q": q, "lin_ramp": ramp}, (n, 1))[0]
    exact = uv.astype(np.float64) * size - 0.5
    err = np.abs(out[:, :2] - exact)
    worst = float(err.max())
    return {"max_weight_error": worst,
            "weight_bits": float(-math.log2(worst)) if worst > 0 else float("inf")}


def measure_denormals(target) -> dict:
    """Whether arithmetic keeps denormals: x * 1 and x + 0 on x = 1e-39 (operands from a
    texture, so nothing folds at compile time), and a plain copy of the texel."""
    t = np.zeros((1, 1, 4), np.float32)
    t[0, 0] = [1e-39, 1.0, 0.0, 0.0]
    r = _run_body(target, "vec4 v = fetch(t, sg_pixel);\n"
                          "sg_out_r = vec4(v.x * v.y, v.x + v.z, v.x, 0.0);",
                  {"t": t}, (1, 1))[0, 0]
    return {"mul": bool(r[0] != 0), "add": bool(r[1] != 0), "copy": bool(r[2] != 0)}


# ---- the table ---------------------------------------------------------------------------------
BEGIN, END = "<!-- parity:begin (generated by `shadergen precision`) -->", "<!-- parity:end -->"


def _markdown_row(r: Row, ran: list[str], notes: list[str]) -> str:
    """One builtin's line of the table; the notes its status cites are appended to `notes`."""
    from .target import targets
    b = r.builtin
    cells = []
    for t in ran:
        c = _fmt_ulp(r.max_ulp[t])
        f = r.by_form.get(t, {})
        if len(f) > 1 and abs(f["vec4"] - f["scalar"]) > max(1.0, 0.5 * min(f.values())):
            c += f" ({'; '.join(f'{k}: {_fmt_ulp(v)}' for k, v in f.items())})"
        if _bound_for(b, targets()[t]).ulp is None:
            c += f" (abs {r.max_abs[t]:.2g}{', |x| <= 100' if b.abs_where else ''})"
        cells.append(c)
    st = sorted({status(r, t) for t in ran})
    marks = []
    for t in ran:
        if status(r, t) == "explained":
            for why in explanations(r, t):
                if why not in notes:
                    notes.append(why)
                marks.append(f"note {notes.index(why) + 1}")
    labels = undefined_labels()
    for t in ran:
        if status(r, t) == "no bound":
            spec = spec_of(targets()[t])
            label = f" (note {labels[spec.name]})" if spec.name in labels else ""
            marks.append(f"{spec.title}: no bound{label}")
    stxt = ", ".join(s for s in st if s not in ("no bound",)) or "-"
    if marks:
        stxt += "; " + ", ".join(dict.fromkeys(marks))
    bounds = [bd.text for bd in b.bounds.values()]
    return "| " + " | ".join(_cell(x) for x in [f"`{b.call}`", b.domain, str(r.n), *cells,
                                                 *bounds, stxt]) + " |"


def markdown(rows: list[Row], devices: dict[str, str], measured: dict[str, dict]) -> str:
    """The generated block of docs/precision.md."""
    from .target import targets
    tn = [t for t in sorted(targets()) if t in devices]
    ran = [t for t in tn if not devices[t].startswith("skipped")]
    out = [BEGIN, "", "Measured on:", ""]
    out += [f"- `{t}`: {devices[t]}" for t in tn]
    out += ["", "| function | domain scored | inputs | " +
            " | ".join([f"{t} max ULP" for t in ran] +
                       [f"{s.title} bound" for s in specs().values()]) + " | status |",
            "|---|---|---|" + "---|" * (len(ran) + len(specs())) + "---|"]
    notes: list[str] = []
    out += [_markdown_row(r, ran, notes) for r in rows]
    out += ["", "Notes:", ""]
    out += [f"{i}. {n}" for i, n in enumerate(notes, 1)]
    labels = undefined_labels()
    out += [f"- {labels[n]}. {s.undefined_note}" for n, s in specs().items() if n in labels]
    out += [""]
    if measured:
        out += ["Measured conventions:", "",
                "| target | bilinear weight error (texel steps) | weight bits | denormals kept: "
                "x*1 / x+0 / copy |", "|---|---|---|---|"]
        for t, m in measured.items():
            bl, dn = m["bilinear"], m["denormals"]
            yn = lambda v: "yes" if v else "flushed"     # noqa: E731
            err = bl["max_weight_error"]
            bits = "exact (float weights)" if err == 0 else f"{bl['weight_bits']:.1f}"
            out.append(f"| `{t}` | {err:.3g} | {bits} | "
                       f"{yn(dn['mul'])} / {yn(dn['add'])} / {yn(dn['copy'])} |")
        out.append("")
    out.append(END)
    return "\n".join(out)


def regenerate(doc: str | None, target_names: list[str] | None = None) -> tuple[str, list[Row]]:
    """Run the suite and the measurements; return the document with its generated block
    replaced (or just the block when doc is None) and the rows."""
    from .runners import BackendUnavailable
    from .target import targets
    rows, devices = run_suite(target_names)
    measured = {}
    for t in sorted(devices):
        if devices[t].startswith("skipped"):
            continue
        try:
            measured[t] = {"bilinear": measure_bilinear(targets()[t]),
                           "denormals": measure_denormals(targets()[t])}
        except BackendUnavailable:
            pass
    block = markdown(rows, devices, measured)
    if doc is None:
        return block, rows
    if BEGIN in doc and END in doc:
        head, rest = doc.split(BEGIN, 1)
        return head + block + rest.split(END, 1)[1], rows
    return doc.rstrip("\n") + "\n\n" + block + "\n", rows
