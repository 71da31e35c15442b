"""skin_sss_premask (slides 62-63): the light premultiplied by its skin bit, every 8-bit code
decoded right on every backend; fed to skin_sss_screen's table form it keeps light from
outside the skin out."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen import api
from shadergen.target import targets
from shadergen.testing import require_runner


@pytest.mark.parametrize("backend", sorted(targets()))
def test_every_code_decodes_its_skin_bit(backend):
    require_runner(targets()[backend].runner)
    h, w = 16, 16                                  # all 256 codes
    code = np.arange(256).reshape(h, w)
    rgb = np.random.default_rng(1).uniform(0.0, 2.0, (h, w, 3))
    light = np.concatenate([rgb, (code / 255.0)[..., None]], -1)
    out = api.run_technique("skin_sss_premask", {"light": light}, backend=backend)["masked"]
    bit = (code % 2)[..., None]
    want = np.concatenate([rgb.astype(np.float16).astype(np.float32) * bit, bit], -1)
    assert np.array_equal(out, want.astype(np.float32)), backend
