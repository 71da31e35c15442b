"""water_swamp's input (catalogue section 7, seed slide 102): water_swamp_blur, the blurred
back buffer of the water scene (shadergen/inputs/water_scene.py) with the sun-shadow mask in
alpha."""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator
from shadergen.inputs.water_scene import water_backbuffer, water_bottom


def sun_shadow(p: np.ndarray) -> np.ndarray:
    """Sun shadow mask on the scene (1 lit, 0 shadowed): soft blobs of overhanging trees."""
    x, z = p[..., 0], p[..., 2]
    blobs = np.sin(0.9 * x + 0.5 * np.sin(0.7 * z)) * np.sin(0.8 * z + 0.4 * np.sin(1.1 * x))
    return np.clip(0.5 + 1.5 * blobs, 0.0, 1.0)


@generator("water_swamp_blur", reduce="mean")
def water_swamp_blur(w, h, rng):
    """Swamp water's blurred back buffer (slide 102: "1/32 of original buffer", the scale
    water_swamp's technique.toml declares): rgb = the mean of the water_backbuffer texels it
    covers, a = the sun shadow mask of what they show, averaged alike ("BB holds sun shadow
    mask in alpha"). Declared reduce="mean": this returns the values at the size it is given,
    and the generic path (shadergen.inputs.make_inputs) asks for them at 1/scale times the
    input's size and takes the mean of each 1/scale x 1/scale block (at scale 1, nothing
    is averaged)."""
    bb = water_backbuffer(w, h, rng).astype(np.float64)
    p = water_bottom(w, h, rng).astype(np.float64)[..., :3]
    return np.concatenate([bb[..., :3], sun_shadow(p)[..., None]], -1)
