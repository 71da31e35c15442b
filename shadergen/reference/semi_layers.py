"""Helpers the semi-transparent references share (seed slides 32-46; TECHNIQUES.md s4): the
integer pixel grid, the 2x2 quad position and mirrored neighbour sampling of the dithered
G-buffer patterns. The references themselves are techniques/semi_*/reference.py.

Written from the slides' description, vectorised over the whole image (no per-pixel logic
mirrored from the templates):
- slide 34: a 2x2 quad carries 2 layers 75:25 or 50:50, 3 layers 50:25:25, 4 layers
  25:25:25:25; slide 36: reconstruct a layer's lighting from the valid samples of the
  neighbourhood, weighted, unless the pixel is the layer's own;
- slides 39-40: single layer on a checkerboard with albedo 1; cross reconstruction (even
  pixel: corners = light buffer, middle = background; odd: the reverse), manual blend;
- slide 41 + Kircher & Lawrance, "Inferred Lighting" (Sandbox 2009): discontinuity-sensitive
  upsampling, i.e. bilinear weights of the low-res taps biased by depth / object id / normal
  comparisons with the full-resolution G-buffer, renormalised.
"""
from __future__ import annotations

import numpy as np


def f64(a: np.ndarray) -> np.ndarray:
    return np.asarray(a, np.float64)


def pixel_grid(h: int, w: int):
    yy, xx = np.mgrid[0:h, 0:w]
    return xx, yy


def shifted(img: np.ndarray, dx: int, dy: int) -> np.ndarray:
    """img sampled at (x + dx, y + dy), mirrored (edge not repeated) outside the image."""
    pad = np.pad(img, ((1, 1), (1, 1), (0, 0)), mode="reflect")
    h, w = img.shape[:2]
    return pad[1 + dy:1 + dy + h, 1 + dx:1 + dx + w]


def quad_position(xx: np.ndarray, yy: np.ndarray) -> np.ndarray:
    return (xx % 2) + 2 * (yy % 2)
