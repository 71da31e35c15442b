"""The camera and its transforms: shadergen's one convention (docs/camera.md), float64 on the host.

Everything that builds a camera -- the references, the input generators, the tests, the pack's
manifest -- builds it here, so that the convention is written once:

- world space is right-handed with y up, in metres;
- column vectors: a point p goes to M @ p (homogeneous, w = 1 for points, 0 for directions);
  a matrix is stored row-major here, so a GL host uploads it with transpose = GL_TRUE (or
  uploads M.T), as column-major GLSL `mat4` expects;
- view space is OpenGL's eye space: the camera at the origin looking down -z, x to the right of
  the image, y to its top (the glass G-buffers' "view-space position");
- the camera is stated by eye, look_at, an up direction and a roll (radians; positive turns
  the camera counterclockwise about its view direction as seen from behind it, so the image
  turns clockwise), or by yaw / pitch / roll angles: orientation Ry(yaw) Rx(pitch) Rz(roll),
  yaw positive to the left (about +y), pitch positive upwards (about +x);
- a symmetric perspective of vertical field of view fov_y, focal = 1 / tan(fov_y / 2), aspect
  = width / height; clip space per target (CLIP): GL's z/w in [-1, 1] (near -> -1), Vulkan's
  in [0, 1] (near -> 0); y is NOT flipped by default, so that ndc y = -1 lands on row 0 of the
  image on GL and Vulkan alike (the pack's pixel_origin convention); `y_flip=True` gives the
  matrix of a Vulkan host that presents its images directly instead;
- ndc -> uv: uv = ndc.xy / 2 + 1/2, so uv.y = 0 is row 0 (texel_centres convention).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# Clip-space depth range of each convention: what z/w the near and far planes land on.
CLIP = {"gl": (-1.0, 1.0), "vulkan": (0.0, 1.0)}

# The convention in words, for the manifest (pack.py) and docs/camera.md: one place.
CONVENTION = {
    "handedness": "right-handed world, y up, metres",
    "vectors": "column vectors: p' = M p; matrices given row-major (upload transposed, or "
               "with transpose = GL_TRUE, for GLSL's column-major mat4)",
    "view_space": "camera at the origin looking down -z, x right, y up (OpenGL eye space)",
    "roll": "radians; positive turns the camera counterclockwise about its view direction "
            "as seen from behind it (the image turns clockwise)",
    "angles": "orientation = Ry(yaw) Rx(pitch) Rz(roll): yaw left about +y, pitch up about +x",
    "projection": "symmetric perspective, focal = 1 / tan(fov_y / 2), aspect = width / height",
    "clip_depth": "gl, glsl_es, opencl, cpp: z/w in [-1, 1]; vulkan: z/w in [0, 1] (near -> "
                  "the low end); the target's clip_space names which",
    "y_flip": "none: ndc y = -1 is row 0 of the image on every target (pixel_origin); a "
              "Vulkan host presenting directly negates P[1][1] or uses a negative viewport "
              "height",
    "uv": "uv = ndc.xy / 2 + 1/2 (uv.y = 0 is row 0)",
}


class CameraError(ValueError):
    """A camera that has no view direction or no up direction (eye at look_at, up along the
    view direction, a non-positive near plane...). Callers that know a source location turn
    it into a located error."""


def _unit(v, what: str) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    n = float(np.linalg.norm(v))
    if not (n > 0.0 and math.isfinite(n)):
        raise CameraError(f"{what} is zero or not finite: {v.tolist()}")
    return v / n


def rotation_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rotation_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rotation_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rotation(yaw: float = 0.0, pitch: float = 0.0, roll: float = 0.0) -> np.ndarray:
    """3x3 orientation Ry(yaw) Rx(pitch) Rz(roll): the camera's axes (columns: right, up,
    backward) in world space."""
    return rotation_y(yaw) @ rotation_x(pitch) @ rotation_z(roll)


def angles(r: np.ndarray) -> tuple[float, float, float]:
    """(yaw, pitch, roll) of a rotation(yaw, pitch, roll) matrix, pitch in [-pi/2, pi/2]."""
    r = np.asarray(r, dtype=np.float64)
    pitch = math.asin(max(-1.0, min(1.0, -r[1, 2])))
    if abs(r[1, 2]) < 1.0 - 1e-12:
        return math.atan2(r[0, 2], r[2, 2]), pitch, math.atan2(r[1, 0], r[1, 1])
    return math.atan2(-r[2, 0], r[0, 0]), pitch, 0.0    # looking straight up or down


def homogeneous(r: np.ndarray | None = None, t=(0.0, 0.0, 0.0)) -> np.ndarray:
    """4x4 [[r, t], [0, 1]]."""
    m = np.eye(4)
    if r is not None:
        m[:3, :3] = r
    m[:3, 3] = t
    return m


def model(translation=(0.0, 0.0, 0.0), yaw: float = 0.0, pitch: float = 0.0,
          roll: float = 0.0, scale=(1.0, 1.0, 1.0)) -> np.ndarray:
    """Object -> world: T R S (scale first, then the rotation, then the translation)."""
    return homogeneous(rotation(yaw, pitch, roll) @ np.diag(np.broadcast_to(
        np.asarray(scale, dtype=np.float64), (3,))), translation)


def inverse_model(translation=(0.0, 0.0, 0.0), yaw: float = 0.0, pitch: float = 0.0,
                  roll: float = 0.0, scale=(1.0, 1.0, 1.0)) -> np.ndarray:
    """World -> object, in closed form: S^-1 R^T T^-1."""
    s = np.broadcast_to(np.asarray(scale, dtype=np.float64), (3,))
    if not np.all(s != 0.0):
        raise CameraError(f"scale {s.tolist()} has a zero component: no inverse")
    rs = np.diag(1.0 / s) @ rotation(yaw, pitch, roll).T
    return homogeneous(rs, -rs @ np.asarray(translation, dtype=np.float64))


def mirror(normal, offset: float = 0.0) -> np.ndarray:
    """4x4 reflection in the plane {x : n . x = offset} (n normalized here): the Householder
    I - 2 n n^T plus the translation 2 offset n. Its own inverse; det -1 (it swaps
    handedness, so a mirrored pass flips its triangles' winding)."""
    n = _unit(normal, "the mirror plane's normal")
    return homogeneous(np.eye(3) - 2.0 * np.outer(n, n), 2.0 * float(offset) * n)


def plane_of(normal, offset: float = 0.0) -> np.ndarray:
    """(n, offset) as one vec4 with n normalized and offset scaled alike: the water plane
    parameter (n . x = w)."""
    raw = np.asarray(normal, dtype=np.float64)
    n = _unit(raw, "the plane's normal")
    return np.append(n, float(offset) / float(np.linalg.norm(raw)))


@dataclass(frozen=True)
class Camera:
    """A pinhole camera: eye, look_at, up (a direction, not necessarily orthogonal to the view
    direction), roll (radians), vertical field of view fov_y (radians), near and far (metres)."""

    eye: tuple = (0.0, 0.0, 0.0)
    look_at: tuple = (0.0, 0.0, -1.0)
    up: tuple = (0.0, 1.0, 0.0)
    roll: float = 0.0
    fov_y: float = math.radians(45.0)
    near: float = 0.1
    far: float = 1000.0

    @classmethod
    def from_angles(cls, eye=(0.0, 0.0, 0.0), yaw: float = 0.0, pitch: float = 0.0,
                    roll: float = 0.0, **kw) -> "Camera":
        """The camera at `eye` turned by rotation(yaw, pitch, roll) from looking down -z."""
        r = rotation(yaw, pitch, roll)
        eye = np.asarray(eye, dtype=np.float64)
        return cls(eye=tuple(eye), look_at=tuple(eye - r[:, 2]), up=tuple(r[:, 1]), **kw)

    @classmethod
    def from_focal(cls, focal: float, **kw) -> "Camera":
        """The camera of a technique parameter focal = 1 / tan(fov_y / 2)."""
        return cls(fov_y=2.0 * math.atan(1.0 / focal), **kw)

    def __post_init__(self):
        if not 0.0 < self.fov_y < math.pi:
            raise CameraError(f"fov_y = {math.degrees(self.fov_y):g} deg is not in (0, 180)")
        if not 0.0 < self.near < self.far:
            raise CameraError(f"near = {self.near:g}, far = {self.far:g}: need 0 < near < far")

    # -- the basis ------------------------------------------------------------------------
    def basis(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(right, up, forward): unit world directions of the image's x, its y, and the view."""
        return basis(self.eye, self.look_at, self.up, self.roll)

    def orientation(self) -> np.ndarray:
        """3x3 view -> world rotation (columns right, up, -forward)."""
        right, up, fwd = self.basis()
        return np.stack([right, up, -fwd], axis=1)

    def angles(self) -> tuple[float, float, float]:
        """(yaw, pitch, roll) of the orientation (the inverse of from_angles)."""
        return angles(self.orientation())

    @property
    def focal(self) -> float:
        """1 / tan(fov_y / 2): the projection's y scale."""
        return 1.0 / math.tan(0.5 * self.fov_y)

    # -- matrices (4x4, column vectors) ---------------------------------------------------
    def view(self) -> np.ndarray:
        """World -> view."""
        r = self.orientation().T
        return homogeneous(r, -r @ np.asarray(self.eye, dtype=np.float64))

    def inverse_view(self) -> np.ndarray:
        """View -> world (the camera's own model matrix)."""
        return homogeneous(self.orientation(), self.eye)

    def projection(self, aspect: float, clip: str = "gl", y_flip: bool = False) -> np.ndarray:
        """View -> clip for `clip` in CLIP: x, y scaled by (focal / aspect, focal), the near
        plane to the low end of the depth range, the far plane to 1; w = -z_view."""
        lo, _ = _clip_range(clip)
        f, n, fa = self.focal, self.near, self.far
        p = np.zeros((4, 4))
        p[0, 0] = f / aspect
        p[1, 1] = -f if y_flip else f
        # z_ndc = (a z + b) / -z: -> lo at z = -n and 1 at z = -far
        p[2, 2] = (fa - lo * n) / (n - fa) if lo else fa / (n - fa)
        p[2, 3] = (1.0 - lo) * fa * n / (n - fa)
        p[3, 2] = -1.0
        return p

    def inverse_projection(self, aspect: float, clip: str = "gl",
                           y_flip: bool = False) -> np.ndarray:
        """Clip -> view, in closed form."""
        p = self.projection(aspect, clip, y_flip)
        q = np.zeros((4, 4))
        q[0, 0], q[1, 1] = 1.0 / p[0, 0], 1.0 / p[1, 1]
        q[2, 3] = -1.0
        q[3, 2], q[3, 3] = 1.0 / p[2, 3], p[2, 2] / p[2, 3]
        return q

    def view_projection(self, aspect: float, clip: str = "gl", y_flip: bool = False):
        return self.projection(aspect, clip, y_flip) @ self.view()

    def mirrored(self, normal, offset: float = 0.0) -> np.ndarray:
        """World -> view of this camera's mirror image in the plane n . x = offset (the planar
        reflection pass's camera): view @ mirror. Its det is -1: the pass flips winding."""
        return self.view() @ mirror(normal, offset)

    # -- the screen -----------------------------------------------------------------------
    def scale(self, aspect: float) -> np.ndarray:
        """(P00, P11) = (focal / aspect, focal)."""
        return np.array([self.focal / aspect, self.focal])

    def rays(self, w: int, h: int) -> np.ndarray:
        """(h, w, 3) unit world directions through the pixel centres of a w x h image, row 0
        = ndc y -1 (the pack's pixel_origin: the bottom of the picture)."""
        right, up, fwd = self.basis()
        t = math.tan(0.5 * self.fov_y)
        sx = ((np.arange(w) + 0.5) / w * 2 - 1) * t * (w / h)
        sy = ((np.arange(h) + 0.5) / h * 2 - 1) * t
        x, y = np.meshgrid(sx, sy)
        d = fwd + x[..., None] * right + y[..., None] * up
        return d / np.linalg.norm(d, axis=-1, keepdims=True)

    def project(self, points: np.ndarray, aspect: float) -> np.ndarray:
        return project(points, self.eye, self.basis(), self.scale(aspect))

    def depth(self, points: np.ndarray) -> np.ndarray:
        return depth(points, self.eye, self.basis())

    def reconstruct(self, uv: np.ndarray, depth_: np.ndarray, aspect: float) -> np.ndarray:
        return reconstruct(uv, depth_, self.eye, self.basis(), self.scale(aspect))


def basis(eye, look_at, up=(0.0, 1.0, 0.0), roll: float = 0.0, unit=None):
    """(right, up, forward) of a camera (the convention's basis, roll applied). `unit`
    normalizes; by default a degenerate camera is a CameraError, while a reference passes
    its zero-safe normalize to follow the shaders' safe_normalize instead."""
    strict = unit is None
    unit = unit or _unit
    eye = np.asarray(eye, dtype=np.float64)
    fwd = unit(np.asarray(look_at, dtype=np.float64) - eye, "look_at - eye (the view direction)") \
        if strict else unit(np.asarray(look_at, dtype=np.float64) - eye)
    right = np.cross(fwd, np.asarray(up, dtype=np.float64))
    if strict and not np.linalg.norm(right) > 1e-12 * np.linalg.norm(up):
        raise CameraError(f"up {list(up)} is along the view direction {fwd.tolist()}: "
                          f"the image has no up")
    right = unit(right, "cross(forward, up)") if strict else unit(right)
    upv = np.cross(right, fwd)
    if roll == 0.0:          # exactly the unrolled basis (what the water passes compute)
        return right, upv, fwd
    c, s = math.cos(roll), math.sin(roll)
    return c * right + s * upv, c * upv - s * right, fwd


def project(points, eye, basis_, scale) -> np.ndarray:
    """World points (..., 3) -> uv (..., 2) of the image, uv = ndc / 2 + 1/2 (x, y do not
    depend on the clip space); scale = (P00, P11). Points at or behind the eye are clamped
    to a view depth of 1e-4 m, as the water passes do."""
    right, up, fwd = basis_
    v = np.asarray(points, dtype=np.float64) - np.asarray(eye, dtype=np.float64)
    z = np.maximum(v @ fwd, 1e-4)[..., None]
    return 0.5 + 0.5 * np.asarray(scale) * np.stack([v @ right, v @ up], -1) / z


def depth(points, eye, basis_) -> np.ndarray:
    """Linear view depth (metres along the view direction, -z_view) of world points."""
    return (np.asarray(points, dtype=np.float64) - np.asarray(eye, dtype=np.float64)) @ basis_[2]


def reconstruct(uv, depth_, eye, basis_, scale) -> np.ndarray:
    """uv (..., 2) and linear view depth (...) -> world points (..., 3)."""
    right, up, fwd = basis_
    s = (2.0 * np.asarray(uv, dtype=np.float64) - 1.0) / np.asarray(scale)
    ray = fwd + s[..., :1] * right + s[..., 1:] * up
    return np.asarray(eye, dtype=np.float64) + np.asarray(depth_)[..., None] * ray


def _clip_range(clip: str) -> tuple[float, float]:
    try:
        return CLIP[clip]
    except KeyError:
        raise CameraError(f"unknown clip space {clip!r}: one of {', '.join(CLIP)}") from None


def clip_space(target) -> str:
    """The clip-space convention of a target (its target.toml `clip_space`, inherited)."""
    from .target import targets
    t = targets()[target] if isinstance(target, str) else target
    clip = t.options.get("clip_space", "gl")
    _clip_range(clip)
    return clip


# -- the camera as technique parameters -------------------------------------------------------
# A technique that reads the camera names, in its technique.toml `[camera]` table, which of
# its parameters carries which quantity of the camera; `params_for` fills them from a Camera.
# Quantities (docs/camera.md):
#   eye         vec3  the camera position (world)
#   look_at     vec3  the point looked at
#   up          vec3  the image's up direction in world space, roll applied (basis()[1])
#   focal       float 1 / tan(fov_y / 2)
#   fov_y       float vertical field of view, in the parameter's unit (deg or rad)
#   proj        vec2  (P00, P11) = (focal / aspect, focal)
#   env_yaw, env_pitch, env_roll  float  the view -> world orientation as angles (rad)
QUANTITIES = ("eye", "look_at", "up", "focal", "fov_y", "proj", "env_yaw", "env_pitch",
              "env_roll")


def quantity(cam: Camera, name: str, aspect: float, unit: str = ""):
    if name == "eye":
        return [float(c) for c in cam.eye]
    if name == "look_at":
        return [float(c) for c in cam.look_at]
    if name == "up":
        return [float(c) for c in cam.basis()[1]]
    if name == "focal":
        return cam.focal
    if name == "fov_y":
        return math.degrees(cam.fov_y) if unit == "deg" else cam.fov_y
    if name == "proj":
        return [cam.focal / aspect, cam.focal]
    if name in ("env_yaw", "env_pitch", "env_roll"):
        return cam.angles()[("env_yaw", "env_pitch", "env_roll").index(name)]
    raise CameraError(f"unknown camera quantity {name!r}: one of {', '.join(QUANTITIES)}")


def params_for(technique, cam: Camera, aspect: float) -> dict:
    """The parameter values of `technique` (a catalog.Technique) that carry `cam`."""
    return {param: quantity(cam, q, aspect, technique.params[param].unit)
            for q, param in technique.camera.items()}
