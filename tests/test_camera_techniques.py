"""Every technique that reads the camera, through a pitched and rolled camera
(shadergen/camera.py, docs/camera.md): its [camera] parameters filled from one Camera, the
reference against every backend within the technique's tolerance; and the camera's meaning
checked where it has one the reference alone can show (the environment map's frame, the water
plane)."""
from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from shadergen import api, camera
from shadergen.catalog import techniques
from shadergen.reference import REFERENCES
from shadergen.target import targets
from shadergen.testing import EXAMPLES, assert_example_validates, require_runner

SIZE = (96, 64)
ASPECT = SIZE[0] / SIZE[1]
# Near the water scene's camera (eye (0, 3, 4) looking 31 deg down, shadergen/inputs/
# water_scene.py), so its inputs stay in view, but turned left, pitched 34 deg down and rolled
# 20 deg: no axis of the image lines up with the world's.
PITCHED_ROLLED = camera.Camera.from_angles(eye=(0.4, 3.1, 4.2), yaw=0.15, pitch=-0.6,
                                          roll=0.35, fov_y=math.radians(60.0))
# an arbitrary water plane (tilted, offset, n not unit) besides the camera
EXTRA = {"water_surface": {"plane": [0.08, 2.0, -0.1, 0.05]},
         "water_swamp": {"plane": [-0.06, 1.5, 0.12, -0.03]}}

DEFAULTS = {n: {k: p.default for k, p in t.params.items()} for n, t in techniques().items()}
CAMERA_TECHNIQUES = sorted(n for n, t in techniques().items() if t.camera)
CASES = [(n, b) for n in CAMERA_TECHNIQUES for b, t in sorted(targets().items())
         if t.runner and t.emits(n)]


def _params(name: str) -> dict:
    t = techniques()[name]
    return camera.params_for(t, PITCHED_ROLLED, ASPECT) | EXTRA.get(name, {})


def test_every_technique_that_reads_the_camera_says_which_parameters_carry_it():
    """A technique whose parameters name the camera (eye, look_at, camera_pos, fov, the
    perspective scale, the view's yaw) has a [camera] table, and its table names real
    parameters and quantities."""
    reads = re.compile(r"^(eye|look_at|up|camera_pos|fov_y|proj|env_(yaw|pitch|roll)|focal)$")
    for name, t in techniques().items():
        named = sorted(p for p in t.params if reads.match(p))
        assert sorted(t.camera.values()) == named, name
        for q, p in t.camera.items():
            assert q in camera.QUANTITIES and p in t.params, (name, q, p)
    assert len(CAMERA_TECHNIQUES) >= 16


@pytest.mark.parametrize("name", CAMERA_TECHNIQUES)
def test_the_camera_changes_the_reference(name):
    """The pitched and rolled camera's parameters are read: the reference moves by more than
    10x the technique's tolerance."""
    inputs = api.default_inputs(name, SIZE)
    base = api.run_reference(name, inputs)
    moved = api.run_reference(name, inputs, _params(name))
    tol = techniques()[name].tolerance.max_abs
    assert any(np.abs(moved[o] - base[o]).max() > 10 * tol for o in base), name


@pytest.mark.parametrize("name,backend", CASES)
def test_pitched_and_rolled_camera_on_every_backend(name, backend):
    require_runner(targets()[backend].runner)
    case = api.validate_technique(name, _params(name), backends=[backend], size=SIZE)
    assert not case.error, case.error
    assert case.ok, [(b.backend, {o: m.max_abs for o, m in b.metrics.items()})
                     for b in case.backends]


def test_environment_map_frame_follows_the_camera():
    """The dual-paraboloid lookup depends on the world direction only: a world-space surface
    seen through the pitched and rolled camera (its G-buffer turned into that camera's view
    space) reflects what the same surface shows through an unturned camera. (The reference
    itself, on float64 inputs: the float16 G-buffer would round the turned normals anew.)"""
    name = "reflection_dual_paraboloid"
    ref = lambda inp, p: REFERENCES[name](inp, DEFAULTS[name] | p)  # noqa: E731
    inputs = {k: v.astype(np.float64) for k, v in api.default_inputs(name, SIZE).items()}
    o = PITCHED_ROLLED.orientation()                   # view -> world
    turned = dict(inputs)
    for k in ("normal", "position"):
        a = inputs[k].astype(np.float64).copy()
        a[..., :3] = a[..., :3] @ o                    # world -> the camera's view: o^T v
        turned[k] = a
    want = ref(inputs, {})["color"]
    got = ref(turned, camera.params_for(techniques()[name], PITCHED_ROLLED, ASPECT))["color"]
    np.testing.assert_allclose(got, want, atol=1e-9)
    # the old yaw-only turn is wrong for this camera
    yaw_only = ref(turned, {"env_yaw": PITCHED_ROLLED.angles()[0]})["color"]
    assert np.abs(yaw_only - want).max() > 0.05


def test_water_plane_is_any_plane():
    """The reflected point is mirrored in the plane the parameter states: (n, w) and (k n, k w)
    are the same plane; the default is y = 0 exactly; a tilted plane moves the reflection."""
    name = "water_surface"
    inputs = api.default_inputs(name, SIZE)
    run = lambda plane: api.run_reference(name, inputs, {"plane": plane})["color"]  # noqa: E731
    np.testing.assert_array_equal(run([0.0, 1.0, 0.0, 0.0]), api.run_reference(name, inputs)["color"])
    np.testing.assert_allclose(run([0.1, 2.0, -0.2, 0.4]), run([0.05, 1.0, -0.1, 0.2]), atol=1e-12)
    assert np.abs(run([0.1, 1.0, 0.0, 0.0]) - run([0.0, 1.0, 0.0, 0.0])).max() > 1e-3


# -- the scene's camera (docs/dsl.md, "The camera"; examples/camera.sg) ------------------------
EXAMPLE_CAMERA = camera.Camera(eye=(0.4, 3.1, 4.2), look_at=(0.1, 0.2, -0.5),
                               roll=math.radians(20.0), fov_y=math.radians(60.0))


def test_scene_camera_reaches_every_camera_technique_as_uniforms(tmp_path):
    """examples/camera.sg states its camera once: every program of a technique that reads the
    camera has it as uniforms (defaults = the camera's values), named in the manifest."""
    pack = api.build(EXAMPLES / "camera.sg", output=tmp_path / "p")
    m = json.loads((pack / "manifest.json").read_text())
    assert m["conventions"]["camera"] == camera.CONVENTION
    seen = set()
    for v in m["variants"]:
        t = techniques()[v["technique"]]
        if not t.camera:
            assert "camera" not in v
            continue
        seen.add(t.name)
        assert v["camera"]["clip_space"] == ("vulkan" if v["target"] == "vulkan" else "gl")
        want = camera.params_for(t, EXAMPLE_CAMERA, 96 / 64)
        defaults = {u["name"]: u["default"] for u in v["uniforms"]}
        for q, entry in v["camera"]["quantities"].items():
            value = want[entry["param"]]
            if t.params[entry["param"]].uniform:
                np.testing.assert_allclose(defaults[entry["uniform"]], value, rtol=1e-15)
            else:
                assert entry["uniform"] is None
                np.testing.assert_allclose(v["params"][entry["param"]]["value"], value, rtol=1e-15)
    assert seen == {"water_surface", "reflection_dual_paraboloid", "glass_fresnel",
                    "skin_oily_blinn_phong"}


@pytest.mark.parametrize("technique", ["water_surface", "reflection_dual_paraboloid",
                                       "glass_fresnel", "skin_oily_blinn_phong"])
@pytest.mark.parametrize("backend", ["glsl", "opencl"])
def test_scene_camera_example_validates(technique, backend):
    assert_example_validates("camera.sg", technique, backend)


def test_a_material_keeps_its_own_camera_without_a_scene_camera():
    """The same material in a scene without a camera keeps its per-material parameters."""
    from shadergen.dsl.checker import check_source
    src = ("material sea : water { surface = water_surface(eye: (0, 2, 5)) }\n"
           "material calm : water { surface = water_surface() }\n"
           "scene old { use sea }\n"
           "scene cammed { use calm  camera = {eye: (1, 2, 3), look_at: (0, 0, 0), roll: 0.5} }\n"
           "scene plain { use calm }\n")
    prog = check_source(src, "c.sg")
    by = {s.name: s.materials[0].uses[0].params for s in prog.scenes}
    assert by["old"]["eye"].value == [0.0, 2.0, 5.0] and not by["old"]["eye"].uniform
    assert by["cammed"]["eye"].value == [1.0, 2.0, 3.0] and by["cammed"]["eye"].uniform
    cam = camera.Camera(eye=(1, 2, 3), look_at=(0, 0, 0), roll=0.5)
    np.testing.assert_allclose(by["cammed"]["up"].value, cam.basis()[1], rtol=1e-15)
    assert by["plain"]["eye"].value == techniques()["water_surface"].params["eye"].default


@pytest.mark.parametrize("define", ["sea.surface.eye=(0, 3, 4)", "eye=(0, 3, 4)", "focal=2"])
def test_a_define_cannot_split_the_scene_camera(tmp_path, define):
    """-D of a parameter that carries the camera of a scene with a `camera` setting is a
    located E-define (one camera per scene); elsewhere -D of it works as before."""
    from shadergen.errors import ShadergenError
    with pytest.raises(ShadergenError) as e:
        api.build_scene(EXAMPLES / "camera.sg", output=tmp_path / "c", defines=[define])
    assert "E-define" in {d.code for d in e.value.diagnostics}
    assert "carries the camera" in str(e.value)
    api.build_scene(EXAMPLES / "water.sg", output=tmp_path / "w", defines=[define.split(".")[-1]])
