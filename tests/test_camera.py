"""The camera convention (shadergen/camera.py, docs/camera.md): matrix round trips, where a
point in front of the camera lands in each target's clip space, roll and angles."""
from __future__ import annotations

import math

import numpy as np
import pytest

from shadergen import camera as cm
from shadergen.target import targets

# A pitched, rolled and yawed camera away from the origin: no axis lines up by accident.
PITCHED = cm.Camera(eye=(1.5, 2.0, 3.0), look_at=(-0.5, 0.3, -2.0), up=(0.0, 1.0, 0.0),
                    roll=math.radians(25.0), fov_y=math.radians(50.0), near=0.25, far=80.0)
ASPECT = 1.5
EPS = 1e-12          # float64 round trips of O(1..100) values: a few ULP of 1e2


def test_view_and_its_inverse_round_trip():
    v, iv = PITCHED.view(), PITCHED.inverse_view()
    np.testing.assert_allclose(v @ iv, np.eye(4), atol=EPS)
    np.testing.assert_allclose(iv @ v, np.eye(4), atol=EPS)
    # the eye is the view-space origin; the look-at point lies on -z
    np.testing.assert_allclose(v @ [*PITCHED.eye, 1.0], [0, 0, 0, 1], atol=EPS)
    q = v @ [*PITCHED.look_at, 1.0]
    np.testing.assert_allclose(q[:2], [0.0, 0.0], atol=EPS)
    assert q[2] < 0.0
    r = PITCHED.orientation()
    np.testing.assert_allclose(r.T @ r, np.eye(3), atol=EPS)
    assert np.linalg.det(r) == pytest.approx(1.0, abs=EPS)      # right-handed


@pytest.mark.parametrize("clip", sorted(cm.CLIP))
@pytest.mark.parametrize("y_flip", [False, True])
def test_projection_and_its_inverse_round_trip(clip, y_flip):
    p = PITCHED.projection(ASPECT, clip, y_flip)
    np.testing.assert_allclose(p @ PITCHED.inverse_projection(ASPECT, clip, y_flip),
                               np.eye(4), atol=1e-12)


def test_model_and_its_inverse_round_trip():
    args = dict(translation=(3.0, -1.0, 0.5), yaw=0.7, pitch=-0.4, roll=1.1, scale=(2.0, 0.5, 3.0))
    np.testing.assert_allclose(cm.model(**args) @ cm.inverse_model(**args), np.eye(4), atol=EPS)
    with pytest.raises(cm.CameraError):
        cm.inverse_model(scale=(1.0, 0.0, 1.0))


def test_angles_round_trip_and_from_angles():
    for yaw, pitch, roll in [(0.3, -0.6, 1.2), (-2.5, 0.2, -0.4), (0.0, 0.0, 0.0)]:
        r = cm.rotation(yaw, pitch, roll)
        assert cm.angles(r) == pytest.approx((yaw, pitch, roll), abs=1e-12)
        cam = cm.Camera.from_angles((1.0, 2.0, 3.0), yaw, pitch, roll)
        np.testing.assert_allclose(cam.orientation(), r, atol=1e-12)
    # the pitched camera's angles rebuild the same camera
    again = cm.Camera.from_angles(PITCHED.eye, *PITCHED.angles())
    np.testing.assert_allclose(again.view(), PITCHED.view(), atol=1e-12)
    # pitch up looks up, yaw left looks left (from looking down -z)
    assert cm.Camera.from_angles(pitch=0.3).basis()[2][1] > 0.0
    assert cm.Camera.from_angles(yaw=0.3).basis()[2][0] < 0.0


def test_roll_turns_the_image_clockwise():
    # rolled +90 deg (counterclockwise seen from behind): the world's up shows to the image's right
    cam = cm.Camera(eye=(0, 0, 0), look_at=(0, 0, -1), roll=math.radians(90.0))
    uv = cam.project(np.array([0.0, 1.0, -5.0]), aspect=1.0)
    assert uv[0] > 0.5 and uv[1] == pytest.approx(0.5, abs=1e-12)


def test_mirror_is_an_involution_that_swaps_handedness():
    m = cm.mirror((0.3, 1.0, -0.2), 0.7)
    np.testing.assert_allclose(m @ m, np.eye(4), atol=EPS)
    assert np.linalg.det(m) == pytest.approx(-1.0, abs=EPS)
    n = np.array([0.3, 1.0, -0.2]) / np.linalg.norm([0.3, 1.0, -0.2])
    on_plane = 0.7 * n + np.cross(n, [1.0, 0.0, 0.0])
    np.testing.assert_allclose(m @ [*on_plane, 1.0], [*on_plane, 1.0], atol=EPS)
    above = on_plane + 2.0 * n
    np.testing.assert_allclose((m @ [*above, 1.0])[:3], on_plane - 2.0 * n, atol=EPS)
    # y = 0, the still water of the water passes: (x, y, z) -> (x, -y, z)
    np.testing.assert_array_equal(cm.mirror((0, 1, 0))[:3, :3], np.diag([1.0, -1.0, 1.0]))
    # the mirrored camera sees a point where the camera sees its mirror image
    q = np.array([0.4, 1.3, -3.0, 1.0])
    np.testing.assert_allclose(PITCHED.mirrored((0, 1, 0), 0.2) @ q,
                               PITCHED.view() @ (cm.mirror((0, 1, 0), 0.2) @ q), atol=EPS)
    np.testing.assert_allclose(cm.plane_of((0, 2, 0), 1.0), [0, 1, 0, 0.5])


@pytest.mark.parametrize("target", sorted(targets()))
def test_a_point_in_front_lands_in_the_targets_clip_space(target):
    """The documented clip space of each target: on the near plane z/w is the depth range's
    low end (GL -1, Vulkan 0), on the far plane 1, in between inside; right of the view
    direction x > 0, above it y > 0 (no flip: row 0 is ndc y = -1 on every target)."""
    clip = cm.clip_space(target)
    lo, hi = cm.CLIP[clip]
    assert (lo, hi) == ((0.0, 1.0) if target == "vulkan" else (-1.0, 1.0))
    right, up, fwd = PITCHED.basis()
    mvp = PITCHED.view_projection(ASPECT, clip)
    eye = np.asarray(PITCHED.eye)

    def ndc(p):
        c = mvp @ [*p, 1.0]
        assert c[3] > 0.0                      # in front: w = view depth > 0
        return c[:3] / c[3]

    assert ndc(eye + PITCHED.near * fwd)[2] == pytest.approx(lo, abs=1e-12)
    assert ndc(eye + PITCHED.far * fwd)[2] == pytest.approx(hi, abs=1e-12)
    mid = ndc(eye + 5.0 * fwd + 0.5 * right + 0.3 * up)
    assert lo < mid[2] < hi and mid[0] > 0.0 and mid[1] > 0.0
    # x, y agree with the image uv the techniques project with: uv = ndc / 2 + 1/2
    p = eye + 5.0 * fwd + 0.5 * right + 0.3 * up
    np.testing.assert_allclose(0.5 * mid[:2] + 0.5, PITCHED.project(p, ASPECT), atol=1e-12)
    # the corner of the field of view lands on the corner of ndc
    half = math.tan(0.5 * PITCHED.fov_y)
    corner = ndc(eye + 2.0 * (fwd + half * ASPECT * right + half * up))
    np.testing.assert_allclose(corner[:2], [1.0, 1.0], atol=1e-12)
    # a Vulkan host presenting directly flips y
    flipped = PITCHED.projection(ASPECT, clip, y_flip=True) @ PITCHED.view() @ [*p, 1.0]
    assert flipped[1] / flipped[3] == pytest.approx(-mid[1], abs=1e-12)


def test_reconstruct_inverts_project():
    rng = np.random.default_rng(1)
    pts = np.asarray(PITCHED.eye) + rng.normal(size=(50, 3)) + 6.0 * PITCHED.basis()[2]
    uv = PITCHED.project(pts, ASPECT)
    np.testing.assert_allclose(PITCHED.reconstruct(uv, PITCHED.depth(pts), ASPECT), pts,
                               atol=1e-12)


@pytest.mark.parametrize("bad", [dict(look_at=(0, 0, 0)), dict(look_at=(0, 5, 0)),
                                 dict(fov_y=0.0), dict(near=0.0), dict(near=5.0, far=1.0)])
def test_degenerate_cameras_are_refused(bad):
    with pytest.raises(cm.CameraError):
        cm.Camera(eye=(0, 0, 0), **{"look_at": (0, 0, -1), **bad}).view()


def test_a_point_lands_where_the_convention_says_on_gl():
    """On the GL target itself: a point drawn with the projection @ view of the convention
    (uploaded transposed, as docs/camera.md says) lands on the pixel uv = ndc / 2 + 1/2 points
    at (row 0 = ndc y -1, the pack's pixel_origin) with window depth (z/w + 1) / 2."""
    from shadergen.testing import require_runner
    runner = require_runner(targets()["glsl"].runner)
    ctx = runner.ctx
    w, h = 48, 32
    aspect = w / h
    mvp = PITCHED.view_projection(aspect, cm.clip_space("glsl"))
    right, up, fwd = PITCHED.basis()
    eye = np.asarray(PITCHED.eye)
    with ctx:
        prog = ctx.program(
            vertex_shader="#version 450\nuniform mat4 mvp; in vec3 p;\n"
                          "void main() { gl_Position = mvp * vec4(p, 1.0); }\n",
            fragment_shader="#version 450\nout vec4 c;\n"
                            "void main() { c = vec4(gl_FragCoord.z, 1.0, 0.0, 1.0); }\n")
        prog["mvp"].write(mvp.T.astype("f4").tobytes())       # column-major for GLSL
        tex = ctx.texture((w, h), 4, dtype="f4")
        fbo = ctx.framebuffer([tex])
        for k, p in enumerate([eye + 6.0 * fwd + 1.1 * right + 0.7 * up,
                               eye + 20.0 * fwd - 2.5 * right - 4.0 * up]):
            fbo.use()
            fbo.clear(0.0, 0.0, 0.0, 0.0)
            vbo = ctx.buffer(np.asarray(p, "f4").tobytes())
            ctx.vertex_array(prog, [(vbo, "3f", "p")]).render(mode=ctx.POINTS, vertices=1)
            img = np.frombuffer(fbo.read(components=4, dtype="f4"), "f4").reshape(h, w, 4)
            (ys, xs) = np.nonzero(img[..., 1])
            # expected without the matrices: the basis's projection, and GL's documented
            # depth z/w = (f + n) / (f - n) - 2 f n / ((f - n) d) at view depth d
            uv = PITCHED.project(p, aspect)
            assert (list(xs), list(ys)) == ([int(uv[0] * w)], [int(uv[1] * h)]), (k, uv)
            n, f, d = PITCHED.near, PITCHED.far, float(PITCHED.depth(p))
            z_ndc = (f + n) / (f - n) - 2.0 * f * n / ((f - n) * d)
            # window depth (z/w + 1) / 2 (glDepthRange 0, 1), in float32: a few ULP of 1
            assert img[ys[0], xs[0], 0] == pytest.approx(0.5 * z_ndc + 0.5, abs=1e-5)
