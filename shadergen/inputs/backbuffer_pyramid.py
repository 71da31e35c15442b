"""Procedural inputs of the back buffer's pyramid (seed slides 29, 48), read by every glossy or
translucent technique (reflection_spheremap, glass_fresnel, translucency_lerp):

- ``pyramid_level1`` .. ``pyramid_level3``: what the pyramid_downsample stage would produce
  from ``glass_backbuffer``: the back buffer rendered at 2^k times the asked size, then halved
  k times with the [1, 3, 3, 1] kernel (shadergen/pyramid.py's ``downsample``, the formula the
  stage's float64 reference uses, itself validated against the template), each level rounded
  to float16 as the stage would store it; rgb only, a = 1 (what the stage writes).
"""
from __future__ import annotations

import numpy as np

from ..pyramid import downsample
from . import generator, quantize, rgba
from .glass_scene import glass_backbuffer


def pyramid_level(w: int, h: int, k: int) -> np.ndarray:
    img = quantize(glass_backbuffer(w << k, h << k, None)[..., :3], "float16")
    for _ in range(k):
        img = quantize(downsample(img), "float16")
    return rgba(img, 1.0)


@generator("pyramid_level1")
def pyramid_level1(w, h, rng):
    return pyramid_level(w, h, 1)


@generator("pyramid_level2")
def pyramid_level2(w, h, rng):
    return pyramid_level(w, h, 2)


@generator("pyramid_level3")
def pyramid_level3(w, h, rng):
    return pyramid_level(w, h, 3)
