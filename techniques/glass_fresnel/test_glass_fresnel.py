"""glass_fresnel and the glass example (catalogue section 3, seed slides 27-31 and 47-48): the
example scene validates on its targets, and the Fresnel mix goes from refraction at normal
incidence to reflection at grazing incidence."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen.testing import EXAMPLES, require_runner
from shadergen import api
from shadergen.dsl import check_file
from shadergen.reference import normalize, texture
from shadergen.target import targets

TECHNIQUES = ["refraction_masked", "reflection_spheremap", "reflection_dual_paraboloid",
              "glass_fresnel", "pyramid_downsample", "translucency_lerp"]


def test_the_example_scene_validates_on_both_backends():
    scene_targets = check_file(EXAMPLES / "glass.sg").scene(None).targets
    for b in scene_targets:
        require_runner(targets()[b].runner)
    report = api.validate_file(EXAMPLES / "glass.sg")
    assert report.ok, report.failures
    assert sorted({c.technique for c in report.cases}) == sorted(TECHNIQUES)
    assert report.ran == len(scene_targets) * len(report.cases)      # every case on every target
    assert len(report.cases) == len(TECHNIQUES) + 1     # two glass_fresnel: clear, translucent


def _plane(w: int, h: int, depth: float, proj=(2.0, 2.0)) -> np.ndarray:
    """View-space points at `depth` on each pixel-centre ray of a (P00, P11) perspective."""
    uv = texture.pixel_uv(h, w)
    xy = (2.0 * uv - 1.0) * depth / np.asarray(proj)
    return np.concatenate([xy, np.full((h, w, 1), -depth), np.ones((h, w, 1))], -1)


def _fresnel_inputs():
    """A plane at 4 m; left half normals face the eye (N = -I), right half are perpendicular
    to the eye ray (grazing). A back buffer with structure, so reflection != refraction."""
    w, h = 64, 32
    p = _plane(w, h, 4.0)
    i = normalize(p[..., :3])
    grazing = texture.pixel_uv(h, w)[..., 0] >= 0.5
    side = normalize(np.cross(i, [0.0, 1.0, 0.0]))
    nrm = np.where(grazing[..., None], side, -i)
    normal = np.concatenate([nrm, np.ones((h, w, 1))], -1)
    uv = texture.pixel_uv(h, w)
    bb = np.zeros((h, w, 4))
    bb[..., 0] = uv[..., 0]
    bb[..., 1] = 1.0 - uv[..., 1]
    bb[..., 2] = 0.5 + 0.4 * np.sin(9.0 * uv[..., 0] + 5.0 * uv[..., 1])
    bb[..., 3] = 10.0
    lv = {f"level{k}": np.full((h >> k, w >> k, 4), 0.5) for k in (1, 2, 3)}
    return {"normal": normal, "position": p, "backbuffer": bb, **lv}, grazing


@pytest.mark.parametrize("backend", sorted(targets()))
def test_fresnel_mix_normal_vs_grazing_incidence(backend):
    require_runner(targets()[backend].runner)
    inputs, grazing = _fresnel_inputs()
    common = {"tint": [1.0, 1.0, 1.0]}
    glass = api.run_technique("glass_fresnel", inputs, common | {"roughness": 0.0, "ior": 1.5},
                              backend)["color"][..., :3]
    refr = api.run_technique("refraction_masked", {k: inputs[k] for k in
                                                   ("normal", "position", "backbuffer")},
                             common | {"ior": 1.5}, backend)["color"][..., :3]
    refl = api.run_technique("reflection_spheremap", inputs, common | {"roughness": 0.0},
                             backend)["color"][..., :3]
    normal = ~grazing
    # The two components really differ, so a swapped or missing mix would show.
    assert np.mean(np.abs(refr - refl)[normal]) > 0.1
    assert np.mean(np.abs(refr - refl)[grazing]) > 0.1
    # Normal incidence: F = F0 = ((1.5 - 1) / (1.5 + 1))^2 = 0.04 -- mostly refraction.
    np.testing.assert_allclose(glass[normal], (0.96 * refr + 0.04 * refl)[normal], atol=1e-4)
    # Grazing: F -> 1 (cos is ~1e-3 off 0 after the float16 normal: F >= 0.99) -- reflection.
    assert np.max(np.abs(glass - refl)[grazing]) < 0.01
    assert np.mean(np.abs(glass - refr)[grazing]) > 0.1


@pytest.mark.parametrize("backend", ["glsl", "opencl"])
def test_translucency_reads_the_refraction_from_the_blurred_back_buffer(backend):
    """Slide 31: translucency 0 is the clear glass; more reads the refraction from coarser
    pyramid levels, so local contrast under the glass drops while the reflection (roughness,
    Fresnel) is untouched where the glass reflects everything."""
    require_runner(backend)
    inputs = api.default_inputs("glass_fresnel", (96, 64))
    base = {"proj": [2.0 * 64 / 96, 2.0], "tint": [1.0, 1.0, 1.0]}
    clear = api.run_technique("glass_fresnel", inputs, base | {"translucency": 0.0},
                              backend)["color"]
    milky = api.run_technique("glass_fresnel", inputs, base | {"translucency": 1.0},
                              backend)["color"]
    cov = inputs["normal"][..., 3] > 0.99
    both = cov[:, 1:] & cov[:, :-1]
    contrast = lambda img: np.abs(np.diff(img[..., :3], axis=1))[both].mean()
    assert contrast(milky) < 0.7 * contrast(clear)
    assert np.array_equal(milky[~cov], clear[~cov])
