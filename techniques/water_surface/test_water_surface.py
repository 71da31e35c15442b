"""water_surface (catalogue section 7, seed slides 78-111): the example scene, every water
technique's material, validates on every target; each technique's behaviour is tested in its
own folder. Validation of every technique on every target is tests/test_catalogue.py's."""
from __future__ import annotations

import pytest

from shadergen import api
from shadergen.target import targets
from shadergen.testing import EXAMPLES, require_runner


@pytest.mark.slow          # every water material of the example scene: ~11 s
def test_the_example_scene_validates():
    for t in targets().values():
        require_runner(t.runner)
    report = api.validate_file(EXAMPLES / "water.sg", size=(64, 64))   # the FFT field: 64x64
    assert report.ok, report.failures
    assert {c.technique for c in report.cases} == {
        "water_gerstner", "water_rgbm_encode", "water_rgbm_decode", "water_surface",
        "water_underwater", "water_caustics", "water_swamp", "water_normal_blend",
        "water_fft_spectrum", "water_fft_butterfly", "water_fft_normal", "water_reflection_blur",
        "water_ns_advect", "water_ns_jacobi", "water_ns_project", "water_ns_normal", "water_muddy",
        "water_gerstner_mesh", "water_river", "water_decals"}
