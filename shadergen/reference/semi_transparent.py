"""Semi-transparent, lit surfaces in the deferred path (seed slides 32-46; TECHNIQUES.md s4).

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

from ..tables.semi import LAYER_PATTERNS
from . import reference, rgba

def _f64(a: np.ndarray) -> np.ndarray:
    return np.asarray(a, np.float64)


def _pixel_grid(h: int, w: int):
    yy, xx = np.mgrid[0:h, 0:w]
    return xx, yy


def _shifted(img: np.ndarray, dx: int, dy: int) -> np.ndarray:
    """img sampled at (x + dx, y + dy), mirrored (edge not repeated) outside the image."""
    pad = np.pad(img, ((1, 1), (1, 1), (0, 0)), mode="reflect")
    h, w = img.shape[:2]
    return pad[1 + dy:1 + dy + h, 1 + dx:1 + dx + w]


def _quad_position(xx: np.ndarray, yy: np.ndarray) -> np.ndarray:
    return (xx % 2) + 2 * (yy % 2)


@reference("semi_checker_gbuffer")
def semi_checker_gbuffer(inputs: dict, params: dict) -> dict:
    sn, sp = _f64(inputs["surface_normal"]), _f64(inputs["surface_specular"])
    h, w = sn.shape[:2]
    xx, yy = _pixel_grid(h, w)
    drawn = (((xx + yy) % 2) == params["phase"]) & (sn[..., 3] >= 0.5)
    n = sn[..., :3] / np.linalg.norm(sn[..., :3], axis=-1, keepdims=True)
    albedo = np.stack([np.ones((h, w))] * 3 + [sp[..., 0]], -1)
    normal = np.concatenate([n * 0.5 + 0.5, sp[..., 1:2]], -1)
    keep = drawn[..., None]
    return {"albedo": np.where(keep, albedo, 0.0), "normal": np.where(keep, normal, 0.0)}


def checker_reconstruct(accum: np.ndarray, phase: int) -> tuple[np.ndarray, np.ndarray]:
    """(light, background) rgb from a checkerboard accumulation buffer (slide 40)."""
    a = _f64(accum)[..., :3]
    h, w = a.shape[:2]
    xx, yy = _pixel_grid(h, w)
    cross = (_shifted(a, 1, 0) + _shifted(a, -1, 0) + _shifted(a, 0, 1) + _shifted(a, 0, -1)) / 4
    holds_light = (((xx + yy) % 2) == phase)[..., None]
    light = np.where(holds_light, a, cross)
    background = np.where(holds_light, cross, a)
    return light, background


@reference("semi_checker_resolve")
def semi_checker_resolve(inputs: dict, params: dict) -> dict:
    light, background = checker_reconstruct(inputs["accum"], params["phase"])
    m = _f64(inputs["surface"])
    alpha = (m[..., 3] * params["opacity"])[..., None]
    color = background * (1.0 - alpha) + m[..., :3] * light * alpha
    return {"color": rgba(color), "light": rgba(light), "background": rgba(background)}


@reference("semi_layers_gbuffer")
def semi_layers_gbuffer(inputs: dict, params: dict) -> dict:
    sn, sp = _f64(inputs["surface_normal"]), _f64(inputs["surface_specular"])
    h, w = sn.shape[:2]
    xx, yy = _pixel_grid(h, w)
    owner = np.asarray(LAYER_PATTERNS[params["pattern"]][1])[_quad_position(xx, yy)]
    drawn = ((owner == params["layer"]) & (sn[..., 3] >= 0.5))[..., None]
    n = sn[..., :3] / np.linalg.norm(sn[..., :3], axis=-1, keepdims=True)
    albedo = np.concatenate([np.ones((h, w, 3)), sp[..., 0:1]], -1)
    normal = np.concatenate([n * 0.5 + 0.5, sp[..., 1:2]], -1)
    return {"albedo": np.where(drawn, albedo, 0.0), "normal": np.where(drawn, normal, 0.0)}


def layers_reconstruct(accum: np.ndarray, pattern: int) -> list[np.ndarray]:
    """Each layer's lighting (rgb) from a 2x2-pattern light buffer (slide 36): the pixel's own
    sample where it belongs to the layer, else the mean of the layer's samples in the 3x3
    neighbourhood weighted by a tent of radius 2 ((2 - |dx|)(2 - |dy|) / 4)."""
    a = _f64(accum)[..., :3]
    h, w = a.shape[:2]
    xx, yy = _pixel_grid(h, w)
    owners = np.asarray(LAYER_PATTERNS[pattern][1])
    owner = owners[_quad_position(xx, yy)]
    owner_pad = np.pad(owner, 1, mode="reflect")
    out = []
    for k in range(owners.max() + 1):
        num, den = np.zeros_like(a), np.zeros((h, w, 1))
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                weight = (2 - abs(dx)) * (2 - abs(dy)) / 4.0
                valid = owner_pad[1 + dy:1 + dy + h, 1 + dx:1 + dx + w] == k
                wv = (weight * valid)[..., None]
                num += wv * _shifted(a, dx, dy)
                den += wv
        out.append(np.where((owner == k)[..., None], a, num / den))
    return out


@reference("semi_layers_resolve")
def semi_layers_resolve(inputs: dict, params: dict) -> dict:
    lights = layers_reconstruct(inputs["accum"], params["pattern"])
    color = _f64(inputs["solid"])[..., :3] * lights[0]
    for k in range(1, len(lights)):        # back to front: layer 1 is the backmost
        m = _f64(inputs[f"layer{k}"])
        alpha = m[..., 3:4]
        color = (1.0 - alpha) * color + alpha * m[..., :3] * lights[k]
    h, w = color.shape[:2]
    out = {"color": rgba(color)}
    for k in range(4):
        out[f"light{k}"] = rgba(lights[k]) if k < len(lights) else np.zeros((h, w, 4))
    return out


def bilinear_upscale(lo: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """Plain bilinear 2x upscale (texel centres at +0.5, clamp to edge): the baseline the
    bilateral filter is compared with in benchmarks/bench_reconstruction.py."""
    return _dsf(lo, size, None)


def _dsf(lo: np.ndarray, size: tuple[int, int], geometry) -> np.ndarray:
    """Upsample lo (h/2, w/2, c) to size = (w, h). geometry = None: plain bilinear; else
    (weight_fn) giving each tap's non-negative bias from its low-res texel indices."""
    w, h = size
    lo = _f64(lo)[: h // 2, : w // 2]
    lh, lw = lo.shape[:2]
    # Full-res pixel centre x + 0.5 in low-res texel units, minus the texel-centre offset.
    u = (np.arange(w) + 0.5) / 2.0 - 0.5
    v = (np.arange(h) + 0.5) / 2.0 - 0.5
    x0, y0 = np.floor(u).astype(int), np.floor(v).astype(int)
    fu, fv = u - x0, v - y0
    taps = []
    for oy in (0, 1):
        for ox in (0, 1):
            tx = np.clip(x0 + ox, 0, lw - 1)
            ty = np.clip(y0 + oy, 0, lh - 1)
            bw = (fu if ox else 1.0 - fu)[None, :] * (fv if oy else 1.0 - fv)[:, None]
            taps.append((tx, ty, bw))
    if geometry is None:
        weights = [bw for _, _, bw in taps]
    else:
        weights = geometry(taps)
    num = sum(wt[..., None] * lo[ty[:, None], tx[None, :]] for (tx, ty, _), wt in zip(taps, weights))
    return num / sum(weights)[..., None]


@reference("semi_bilateral_upscale")
def semi_bilateral_upscale(inputs: dict, params: dict) -> dict:
    geom, oid = _f64(inputs["geom"]), _f64(inputs["obj_id"])[..., 0]
    geom_lo, oid_lo = _f64(inputs["geom_lo"]), _f64(inputs["obj_id_lo"])[..., 0]
    h, w = geom.shape[:2]
    z, nrm = geom[..., 3], geom[..., :3]
    tol, cmin, floor_w = params["depth_tolerance"], params["normal_cos"], params["weight_floor"]

    def geometry(taps):
        same, bias = [], []
        for tx, ty, _ in taps:
            gl = geom_lo[ty[:, None], tx[None, :]]
            same.append(oid_lo[ty[:, None], tx[None, :]] == oid)
            depth_ok = np.clip(1.0 - np.abs(gl[..., 3] - z) / (tol * z), 0.0, 1.0)
            normal_ok = np.clip((np.sum(gl[..., :3] * nrm, -1) - cmin) / (1.0 - cmin), 0.0, 1.0)
            bias.append(floor_w + (1.0 - floor_w) * depth_ok * normal_ok)
        any_same = np.any(same, axis=0)
        # Taps of another object get no weight; with no tap of the pixel's object at all,
        # fall back to plain bilinear.
        return [bw * np.where(any_same, s * g, 1.0)
                for (_, _, bw), s, g in zip(taps, same, bias)]

    color = _dsf(inputs["color_lo"][..., :3], (w, h), geometry)
    return {"color": rgba(color)}
