"""water_fft_normal (seed slide 84): the field tiles the water exactly (one patch further gives
the same normal on every backend), a flat field leaves the vertex normal and adds no height,
the normal is the slopes', and leaving out the texel-centre offset is caught. Validation on
every target is tests/test_catalogue.py's; the chained FFT is test_water_fft_butterfly.py's."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen import api
from shadergen.catalog import techniques
from shadergen.reference import normalize
from shadergen.tables.water_fft import FFT_SIZE as N
from shadergen.target import targets
from shadergen.testing import require_runner

TARGETS = sorted(targets())
TOL = techniques()["water_fft_normal"].tolerance.max_abs
PATCH = 32.0


def _inputs(shift=(0.0, 0.0), size=(N, N)):
    inp = {k: v.astype(np.float64) for k, v in api.default_inputs("water_fft_normal",
                                                                  size).items()}
    inp["surface"][..., 0] += shift[0]
    inp["surface"][..., 2] += shift[1]
    return inp


@pytest.mark.parametrize("backend", TARGETS)
def test_the_field_tiles_the_water_exactly(backend):
    """One patch further along x and -z: the same normals and heights; half a patch: not."""
    require_runner(targets()[backend].runner)
    run = lambda inp: api.run_technique("water_fft_normal", inp, {"patch": PATCH},  # noqa: E731
                                        backend)["normal"]
    base = run(_inputs())
    assert np.abs(run(_inputs((PATCH, -PATCH))) - base).max() < TOL
    assert np.abs(run(_inputs((PATCH / 2, 0.0))) - base).max() > 1e-2


@pytest.mark.parametrize("backend", TARGETS)
def test_a_flat_field_leaves_the_vertex_normal(backend):
    require_runner(targets()[backend].runner)
    inp = _inputs()
    inp["field"][:] = 0.0
    out = api.run_technique("water_fft_normal", inp, {"patch": PATCH}, backend)["normal"]
    assert np.abs(out[..., :3] - normalize(inp["normal"][..., :3])).max() < 1e-6
    assert np.array_equal(out[..., 3], inp["normal"][..., 3].astype(np.float32))


def test_the_normal_is_the_slopes_and_the_texel_centre_offset_matters():
    """On a flat vertex basis the normal is normalize(-dh/dx, 1, -dh/dz) (y up) of the field
    at the texel a surface point on sample x_m = m patch / N reads; without the 0.5 / N
    offset the lookup lands half a texel off, well past the tolerance."""
    inp = _inputs()
    inp["normal"][..., :3] = [0.0, 1.0, 0.0]
    m = np.arange(8)
    inp["surface"][0, :8, 0] = m * PATCH / N            # on samples (m, 0)
    inp["surface"][0, :8, 2] = 0.0
    inp["surface"][0, :8, 3] = 1.0
    out = api.run_reference("water_fft_normal", inp, {"patch": PATCH})["normal"]
    f = inp["field"][0, :8]
    want = normalize(np.stack([-f[:, 1], np.ones(8), -f[:, 2]], -1))
    assert np.abs(out[0, :8, :3] - want).max() < 1e-9
    inp["surface"][0, :8, 0] -= 0.5 * PATCH / N         # the offset left out, in effect
    off = api.run_reference("water_fft_normal", inp, {"patch": PATCH})["normal"]
    assert np.abs(off[0, :8, :3] - out[0, :8, :3]).max() > 1e-2
