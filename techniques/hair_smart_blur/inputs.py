"""hair_smart_blur's inputs (catalogue section 6, seed slides 73-74): the dithered frame the
smart blur reads, on the hair scene of shadergen/inputs/hair_sheet.py, killed by the
screen-door thresholds of shadergen/tables/dither.py."""
from __future__ import annotations

import numpy as np

from shadergen.inputs import generator, rgba
from shadergen.inputs.gbuffer import _normalize
from shadergen.inputs.hair_sheet import HAIR_ALBEDO, SKIN_ALBEDO, _sheet, blinn_phong
from shadergen.tables.dither import screen_door_kept

OCCLUDER = (np.array([0.55, 0.3]), 0.22)   # smart-blur scene: a disc in front (uv centre, radius)


def _dithered(w, h):
    """The smart blur's scene: hair written with the screen-door kill of its coverage (the
    strand profile across each card, slide 74's alpha-tested polygon soup), skin 2 cm behind
    it showing through the killed pixels, and an occluder disc (lower right) in front of the
    hair by 0 at its left edge to 12 cm at its right, so the blur's depth ramp (1 up to the
    threshold, 0 at twice it) is crossed. Returns colour, depth, hair flag."""
    p, n, mask, z, f = _sheet(w, h)
    coverage = np.where(mask, np.sqrt(np.clip(1 - np.abs(2 * f - 1), 0, 1)), 0.0)
    coverage = np.round(coverage * 255) / 255          # the 8-bit alpha of a card texture
    x, y = np.meshgrid(np.arange(w), np.arange(h))
    kept = screen_door_kept(x, y, coverage)
    hair = blinn_phong(p, n, HAIR_ALBEDO)
    skin = blinn_phong(p, _normalize(n * [0.3, 1.0, 1.0]), SKIN_ALBEDO)
    colour = np.where(kept[..., None], hair, skin)
    depth = np.where(kept, z, z + 0.02)
    u = (np.arange(w) + 0.5) / w
    v = (np.arange(h) + 0.5) / h
    uu, vv = np.meshgrid(u, v)
    (cx, cy), r = OCCLUDER
    occ = ((uu - cx) * w / h) ** 2 + (vv - cy) ** 2 < r * r
    nearer = 0.06 + 0.06 * (uu - cx) * (w / h) / r
    colour = np.where(occ[..., None], [0.6, 0.4, 0.3], colour)
    depth = np.where(occ, z - nearer, depth)
    return colour, depth, kept & ~occ


@generator("hair_dither_frame")
def hair_dither_frame(w, h, rng):
    """The lit frame with dithered hair: rgb = colour, a = 1."""
    colour, _, _ = _dithered(w, h)
    return rgba(colour)


@generator("hair_dither_depth")
def hair_dither_depth(w, h, rng):
    """r = linear view depth (m), g = hair flag (1 where the hair's G-buffer write survived
    the screen-door kill), b = 0, a = 1."""
    _, depth, flag = _dithered(w, h)
    return rgba(np.stack([depth, flag.astype(float), np.zeros_like(depth)], -1))
