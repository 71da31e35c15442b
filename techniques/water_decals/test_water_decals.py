"""water_decals (catalogue section 7, seed slide 96): behaviour that can fail -- the decal
lies on the water surface at its world extent and nowhere else, is lit per vertex (the
geometric normal, not the per-pixel one) and blends by its coverage. Validation on every
target is tests/test_catalogue.py's; the decal pass reading the sea's surface pass is in the
frame."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen import api
from shadergen.catalog import techniques
from shadergen.target import targets
from shadergen.testing import require_runner

TARGETS = sorted(targets())   # every backend, each skipped where its runner cannot start
DECALS = {n: p.default for n, p in techniques()["water_decals"].params.items()}


def _run(backend, inputs, **p):
    return api.run_technique("water_decals", inputs, DECALS | p, backend)["color"][
        ..., :3].astype(np.float64)


@pytest.mark.parametrize("backend", TARGETS)
def test_the_decal_lies_on_the_water_at_its_extent(backend):
    require_runner(targets()[backend].runner)
    inp = api.default_inputs("water_decals", (96, 64))
    s = inp["surface"].astype(np.float64)
    out = _run(backend, inp)
    changed = np.abs(out - inp["water"][..., :3]).max(-1) > 1e-4
    uv = (s[..., [0, 2]] - DECALS["origin"]) / DECALS["size"]
    inside = (s[..., 3] > 0) & np.all((uv >= 0) & (uv <= 1), -1)
    assert changed.sum() > 50 and not np.any(changed & ~inside)   # on the water, in the extent
    none = _run(backend, inp, opacity=0.0)
    assert np.abs(none - inp["water"][..., :3]).max() < 1e-6     # coverage scales the blend
    bigger = _run(backend, inp, size=[DECALS["size"][0] * 1.01, DECALS["size"][1] * 1.01])
    assert np.abs(bigger - out).max() > techniques()["water_decals"].tolerance.max_abs


@pytest.mark.parametrize("backend", TARGETS)
def test_the_decal_is_lit_per_vertex(backend):
    """Lit with the surface's geometric normal: facing the sun it takes the sun's diffuse,
    facing away only the sky; with the coverage whole, the water behind does not show."""
    require_runner(targets()[backend].runner)
    inp = api.default_inputs("water_decals", (96, 64))
    g = 128.0 / 255.0                                        # exact in the unorm8 decal
    inp["decal"] = np.broadcast_to([g, g, g, 1.0], inp["decal"].shape).copy()
    sun = np.asarray(DECALS["sun_dir"]) / np.linalg.norm(DECALS["sun_dir"])
    facing = dict(inp, normal=np.broadcast_to([*sun, 0.0], inp["normal"].shape).copy())
    away = dict(inp, normal=np.broadcast_to([*-sun, 0.0], inp["normal"].shape).copy())
    s = inp["surface"].astype(np.float64)
    uv = (s[..., [0, 2]] - DECALS["origin"]) / DECALS["size"]
    inside = (s[..., 3] > 0) & np.all((uv > 0.01) & (uv < 0.99), -1)
    lit, dark = _run(backend, facing)[inside], _run(backend, away)[inside]
    want_lit = g * (np.asarray(DECALS["ambient"]) + np.asarray(DECALS["sun_color"]))
    assert np.abs(lit - want_lit).max() < 1e-5
    assert np.abs(dark - g * np.asarray(DECALS["ambient"])).max() < 1e-5
