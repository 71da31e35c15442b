"""The scene's `camera` setting (docs/dsl.md, "The camera"; docs/camera.md):

    camera = {eye: (0, 3, 4), look_at: (0, 0, -1), up: (0, 1, 0), roll: 10deg, fov: 45deg,
              near: 0.1m, far: 1000m}

eye and look_at are required, the rest optional. Every technique of the scene that reads the
camera (its technique.toml `[camera]` table) gets the parameters carrying it from this camera
(shadergen/camera.py's params_for): run-time uniforms whose defaults are the camera's values
where the technique lets the parameter be a uniform, folded constants otherwise. A material
of such a scene that states one of those parameters itself is an error pointing at the new
spelling (E-camera); without a scene camera the per-material parameters work as before.
"""
from __future__ import annotations

import dataclasses
import math

from .. import camera, ir
from ..catalog import techniques
from .types import Converter, parse_type

# field: (type, unit, range, default) -- None default: required
FIELDS = {
    "eye": ("vec3", "m", (-1e4, 1e4), None),
    "look_at": ("vec3", "m", (-1e4, 1e4), None),
    "up": ("vec3", "", (-1e4, 1e4), (0.0, 1.0, 0.0)),
    "roll": ("float", "rad", (-2 * math.pi, 2 * math.pi), 0.0),
    "fov": ("float", "rad", (1e-3, math.pi - 1e-3), math.radians(45.0)),
    "near": ("float", "m", (1e-6, 1e6), 0.1),
    "far": ("float", "m", (1e-6, 1e7), 1000.0),
}
EXAMPLE = "camera = {eye: (0, 3, 4), look_at: (0, 0, -1), fov: 45deg}"


def check(v, error, suggest) -> dict | None:
    """The setting's value as a dict of plain floats (the IR's `settings.camera`), or None
    after reporting every problem with its location."""
    if v.kind != "record":
        error("scene setting 'camera' is a record of the camera's fields", v.span,
              hint=EXAMPLE, code="E-type")
        return None
    out: dict = {}
    ok = True
    for f in v.value:
        if f.name not in FIELDS:
            error(f"the camera has no field '{f.name}'", f.span,
                  hint=suggest(f.name, FIELDS) or "fields: " + ", ".join(FIELDS),
                  code="E-unknown-field")
            ok = False
            continue
        if f.name in out:
            error(f"camera field '{f.name}' given twice", f.span, code="E-duplicate")
            ok = False
            continue
        typ, unit, rng, _ = FIELDS[f.name]
        got = Converter(error, f"camera field '{f.name}'", rng, unit, suggest)(f.value,
                                                                             parse_type(typ))
        if got is None:
            ok = False
        else:
            out[f.name] = [float(c) for c in got] if isinstance(got, (list, tuple)) else float(got)
    missing = [n for n, (_, _, _, d) in FIELDS.items() if d is None and n not in out]
    if missing:
        error(f"the camera needs field(s) {', '.join(missing)}", v.span, hint=EXAMPLE,
              code="E-missing-field")
        return None
    if not ok:
        return None
    for n, (_, _, _, d) in FIELDS.items():
        out.setdefault(n, list(d) if isinstance(d, tuple) else d)
    try:
        of(out).view()
    except camera.CameraError as e:
        error(f"the camera is degenerate: {e}", v.span, hint=EXAMPLE, code="E-camera")
        return None
    return out


def of(settings: dict) -> camera.Camera:
    """The Camera of a checked `camera` setting."""
    return camera.Camera(eye=tuple(settings["eye"]), look_at=tuple(settings["look_at"]),
                         up=tuple(settings["up"]), roll=settings["roll"],
                         fov_y=settings["fov"], near=settings["near"], far=settings["far"])


def apply(settings: dict, span, materials: list[ir.Material], resolution, error
          ) -> list[ir.Material]:
    """The scene's materials with every camera-reading use's camera parameters from the scene
    camera (copies: a material another scene uses keeps its own values)."""
    cam = of(settings)
    aspect = resolution[0] / resolution[1]
    cat = techniques()
    out = []
    for m in materials:
        uses = []
        for u in m.uses:
            t = cat[u.technique]
            if not t.camera:
                uses.append(u)
                continue
            params = dict(u.params)
            for param, value in camera.params_for(t, cam, aspect).items():
                given = params.get(param)
                if given is not None and given.span is not None:
                    q = next(q for q, p in t.camera.items() if p == param)
                    error(f"parameter '{param}' of {t.name} carries the camera ({q}), and this "
                          f"scene states its camera: drop it here", given.span,
                          hint=f"set it in the scene's camera, e.g. {EXAMPLE} (docs/camera.md)",
                          code="E-camera")
                    continue
                p = t.params[param]
                problem = p.problem(value)
                if problem:
                    error(f"the scene camera gives {t.name} {problem}", span, code="E-camera")
                    continue
                params[param] = ir.ParamValue(param, p.type, value, p.uniform, span)
            uses.append(dataclasses.replace(u, params=params))
        out.append(dataclasses.replace(m, uses=uses))
    return out
