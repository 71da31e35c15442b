"""semi_checker_resolve's input kinds (slides 39-40); the scene they are drawn from is
shadergen/inputs/semi_scene.py."""
from __future__ import annotations

from shadergen.inputs import generator, rgba
from shadergen.inputs.semi_scene import checker_accum, scene, sheet_coverage, sheet_light


@generator("semi_checker_accum")
def _checker_accum(w, h, rng):
    """Accumulation buffer of the single-layer technique (phase 1): sheet 1's lighting where
    the sheet covers odd pixels, the shaded scene elsewhere."""
    cov = sheet_coverage(w, h, 1)[..., None]
    bg = scene(w, h)["color"]
    light = cov * sheet_light(w, h, 1) + (1.0 - cov) * bg
    return rgba(checker_accum(light, bg))
