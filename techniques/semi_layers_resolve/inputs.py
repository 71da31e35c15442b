"""semi_layers_resolve's input kinds (slides 34-36); the scene they are drawn from is
shadergen/inputs/semi_scene.py."""
from __future__ import annotations

from shadergen.inputs import generator, rgba
from shadergen.inputs.semi_scene import by_quad, scene, sheet_light


@generator("semi_layers_accum")
def _layers_accum(w, h, rng):
    """Validation light buffer for every pattern: quad position q holds the lighting of layer
    q (the scene, sheets 1-3), so each position carries a different field and any error in a
    template's position -> layer table shows as a diff whichever pattern is validated."""
    lights = [scene(w, h)["light"]] + [sheet_light(w, h, k) for k in (1, 2, 3)]
    return rgba(by_quad(lights))


@generator("semi_solid_albedo")
def _solid_albedo(w, h, rng):
    return rgba(scene(w, h)["albedo"])
