"""A technique's stress domain: which of its inputs hold what (technique.toml `[stress]`), and
the texels each role plants into the validation inputs.

    [stress]
    roles = { normal = "normal", position = "position" }  # input -> role (ROLES below)
    lights = ["light_pos"]        # vec3 parameters that are points the shading aims at:
    eyes = ["camera_pos"]         #   N.L / N.V at 0, +-tiny and 1, a position at each point
    values = { depth = [0.0, 1.0] }   # extra texels of an input (a scalar sets rgb)
    mask = { normal = 1.0 }   # the w its role's texels carry (w is a coverage mask: set)
    backward = 4              # judge against the reference over inputs moved by +-4 ULP:
    backward_reason = "..."   #   where the formula is discontinuous or ill-conditioned
    range = { specular = [0.0, 1e9] }  # an output's declared range (checked, not just finite)
    cases = [{ eye = [0, 0, 0], look_at = [0, 0, 0] }]   # parameter sets always run

The roles are the degenerate values engines meet every frame (sky pixels with zero normals,
denormals, non-unit normals, HDR beyond the encodable range); their texels are quantized to
the input's declared format, so every backend and the reference read the same values.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..catalog import Technique, tomllib

TINY = 1e-7                                 # a grazing tilt: N.L = +-TINY
HALF_MAX = 65504.0                          # IEEE binary16's largest finite value

# role -> texels (x, y, z, w); None in w keeps the generated input's alpha.
ROLES: dict[str, list[tuple]] = {
    # a sky pixel (zero), float32 and float16 denormals, non-unit lengths, an axis, a NaN-free
    # but unnormalised diagonal
    "normal": [(0, 0, 0, None), (1e-40, 0, 0, None), (0, -1e-40, 1e-40, None),
               (1e-40, 1e-40, 1e-40, None), (2e-38, -2e-38, 2e-38, None),   # |v|^2 underflows
               (3e-5, 0, 0, None), (0, 0, 1e-3, None), (0, 0, 1000, None),
               (0.3, -0.2, 0.1, None), (0, 0, -1, None)],
    # world positions: the origin, far away (the declared +-1 km), tiny offsets
    "position": [(0, 0, 0, None), (1000, 1000, -1000, None), (1e-30, 0, 0, None)],
    # colours and radiance: black, denormal, 1, beyond [0, 1] up to the declared light range
    "color": [(0, 0, 0, None), (1e-40, 1e-40, 1e-40, None), (1, 1, 1, None),
              (8, 0, 64, None)],
    # HDR buffers: the colours, then the half-float maximum (beyond every RGBM range)
    "hdr": [(0, 0, 0, None), (1e-40, 1e-40, 1e-40, None), (1, 1, 1, None),
            (8, 0, 64, None), (HALF_MAX, HALF_MAX, HALF_MAX, None)],
    # [0, 1] maps (8-bit): both ends and the middle code
    "unit": [(0, 0, 0, 0), (1, 1, 1, 1), (128 / 255, 128 / 255, 128 / 255, 128 / 255)],
}


@dataclass
class Domain:
    roles: dict[str, str] = field(default_factory=dict)
    lights: list[str] = field(default_factory=list)
    eyes: list[str] = field(default_factory=list)
    values: dict[str, list] = field(default_factory=dict)
    ranges: dict[str, tuple[float, float]] = field(default_factory=dict)
    cases: list[dict] = field(default_factory=list)
    mask: dict[str, float] = field(default_factory=dict)
    backward: int = 0           # ULP of the input perturbation (0: the reference as it is)
    backward_reason: str = ""

    @property
    def aims(self) -> list[str]:
        return self.lights + self.eyes


def domain_of(t: Technique) -> Domain:
    """The `[stress]` table of t's technique.toml (empty where it declares none)."""
    path = t.folder / "technique.toml"
    data = tomllib.loads(path.read_text(encoding="utf-8")).get("stress", {}) \
        if path.is_file() else {}
    d = Domain(dict(data.get("roles", {})), list(data.get("lights", [])),
               list(data.get("eyes", [])), dict(data.get("values", {})),
               {k: tuple(v) for k, v in data.get("range", {}).items()},
               list(data.get("cases", [])), dict(data.get("mask", {})),
               int(data.get("backward", 0)), str(data.get("backward_reason", "")))
    if d.backward and not d.backward_reason.strip():
        raise ValueError(f"{path}: [stress] backward needs a backward_reason")
    for name, role in d.roles.items():
        if name not in t.inputs or role not in ROLES:
            raise ValueError(f"{path}: [stress] roles: {name} = {role!r} (inputs: "
                             f"{', '.join(t.inputs)}; roles: {', '.join(ROLES)})")
    for p in d.aims:
        if t.params.get(p) is None or t.params[p].type != "vec3":
            raise ValueError(f"{path}: [stress] {p!r} is not a vec3 parameter")
    for name in list(d.values) + list(d.mask):
        if name not in t.inputs:
            raise ValueError(f"{path}: [stress] values / mask: no input {name!r}")
    for name in d.ranges:
        if name not in t.outputs:
            raise ValueError(f"{path}: [stress] range: no output {name!r}")
    return d


def texel(value, base: np.ndarray) -> np.ndarray:
    """A declared texel over the generated one `base` (4,): a scalar sets rgb, a tuple sets
    its channels (None keeps the generated channel)."""
    out = np.array(base, np.float64)
    vals = (value, value, value) if np.isscalar(value) else tuple(value)
    for i, v in enumerate(vals):
        if v is not None:
            out[i] = v
    return out
