"""hair_ward_pass (catalogue section 6, seed slide 76): the camera light of the second pass
adds exactly Ward's L = V term, largest where the normal faces the eye."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen.testing import require_runner
from shadergen import api
from shadergen.target import targets
from shadergen.techniques._testing.hair_strands import W, H, ward_inputs

@pytest.mark.parametrize("backend", sorted(targets()))
def test_the_camera_light_adds_ward_with_l_equal_v_largest_facing_the_eye(backend):
    require_runner(targets()[backend].runner)
    inp, n = ward_inputs(0.0)
    back = np.broadcast_to([0.1, 0.2, 0.3, 5.0], (H, W, 4)).copy()
    inp = {k: inp[k] for k in ("normal", "position", "tangent")} | {"back_buffer": back}
    inp["normal"] = inp["normal"].copy()
    inp["normal"][1, :, 3] = 0.0                      # row 1: not hair
    dark = {"light1_color": [0.0] * 3, "light2_color": [0.0] * 3, "rho_s": 0.2,
            "alpha_x": 0.15, "alpha_y": 0.5, "camera_pos": [0.0, 0.0, 10.0]}
    off = api.run_technique("hair_ward_pass", inp, dark | {"camera_light": [0.0] * 3},
                            backend)["color"]
    on = api.run_technique("hair_ward_pass", inp, dark | {"camera_light": [0.5] * 3},
                           backend)["color"]
    bb = api.prepare_inputs("hair_ward_pass", inp)[0]["back_buffer"]
    np.testing.assert_array_equal(off[..., :3], bb[..., :3])   # no light: the back buffer
    np.testing.assert_array_equal(on[1, :, :3], bb[1, :, :3])  # not hair: untouched
    added = (on - off)[0, :, 0]
    # L = V = z: exponent -((V.X/ax)^2 + (V.Y/ay)^2)/(V.N)^2 with X in the xz plane, V.Y = 0.
    vn = n[0, :, 2]                                  # V.N; V.X^2 = 1 - V.N^2 (V.Y = 0)
    expect = 0.2 * 0.5 * np.exp(-(1 - vn ** 2) / (0.15 * vn) ** 2) / (4 * np.pi * 0.15 * 0.5)
    np.testing.assert_allclose(added, expect, rtol=1e-4, atol=1e-7)
    # Largest where the normal faces the eye (tilt 0, the middle column): H = N, exp = 1.
    assert np.argmax(added) == W // 2
    assert abs(added[W // 2] - 0.2 * 0.5 / (4 * np.pi * 0.15 * 0.5)) < 1e-6
