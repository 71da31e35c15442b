"""What the semi-transparent reconstructions give up: their error against full resolution.

The dithered G-buffer techniques (TECHNIQUES.md s4, slides 34-41) shade each layer at only a
share of the pixels and the shipped one keeps background and lighting at 1/4 resolution; this
prints how far each reconstruction lands from the ground truth rendered at every pixel:

- checkerboard (single layer): reconstructed surface lighting and background vs the full
  fields, and the blended result vs the blend of the full fields;
- 2x2 multi-layer patterns (75:25, 50:50, 50:25:25, 25x4): each layer's lighting, and the
  back-to-front composite;
- bilateral upscale of a quarter-resolution buffer vs the full-resolution one, next to a plain
  bilinear upscale; and the whole shipped path (quarter-res checkerboard, reconstruct, both
  buffers bilaterally upscaled, blend at full resolution).

Errors are absolute, in the buffers' linear HDR units (values up to ~1.6). "edges" = pixels
within 1 pixel of an object-id or coverage discontinuity; "smooth" = the others.

    python benchmarks/bench_reconstruction.py [--size 256] [--backend reference|TARGET]

With --backend the reconstructions run on that backend (same figures up to the techniques'
tolerances); the default evaluates the float64 references.
"""
from __future__ import annotations

import argparse
import sys

import numpy as np

from shadergen import api
from shadergen.catalog import techniques
from shadergen.inputs import semi_scene as st
from shadergen.techniques.semi_bilateral_upscale.reference import bilinear_upscale
from shadergen.tables.semi import LAYER_PATTERNS
from shadergen.target import targets


def rgba(a) -> np.ndarray:
    a = np.asarray(a, np.float64)
    if a.shape[-1] == 4:
        return a.astype(np.float32)
    return np.concatenate([a, np.ones(a.shape[:-1] + (1,))], -1).astype(np.float32)


def f16(a) -> np.ndarray:
    """As the light buffers are stored (half float)."""
    return rgba(a).astype(np.float16).astype(np.float32)


def u8(a) -> np.ndarray:
    return (np.round(np.clip(rgba(a), 0.0, 1.0) * 255.0) / 255.0).astype(np.float32)


class Runner:
    def __init__(self, backend: str):
        self.backend = backend

    def __call__(self, technique: str, inputs: dict, params: dict | None = None) -> dict:
        ordered = {n: inputs[n] for n in techniques()[technique].inputs}   # argument order
        if self.backend == "reference":
            return api.run_reference(technique, ordered, params)
        return api.run_technique(technique, ordered, params, backend=self.backend)


def edge_mask(*labels: np.ndarray) -> np.ndarray:
    """Pixels whose 3x3 neighbourhood sees a change of any of the label images."""
    m = np.zeros(labels[0].shape, bool)
    for lab in labels:
        p = np.pad(lab, 1, mode="edge")
        h, w = lab.shape
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                m |= p[1 + dy:1 + dy + h, 1 + dx:1 + dx + w] != lab
    return m


def stats(err: np.ndarray, mask: np.ndarray | None = None) -> str:
    e = np.abs(err[..., :3]).max(-1)
    if mask is not None:
        e = e[mask]
    if e.size == 0:
        return f"{'-':>9} {'-':>9} {'-':>9}"
    rmse = np.sqrt(np.mean(e ** 2))
    return f"{rmse:9.5f} {np.percentile(e, 99):9.5f} {e.max():9.5f}"


HEADER = f"{'':44} {'rmse':>9} {'p99':>9} {'max':>9}"


def row(label: str, err, mask=None) -> None:
    print(f"  {label:42} {stats(err, mask)}")


def bench_checker(run: Runner, w: int, h: int) -> dict:
    s = st.scene(w, h)
    cov = st.sheet_coverage(w, h, 1)
    light_true = st.sheet_light(w, h, 1)
    bg_true = s["color"]
    # Where the sheet is absent its checkerboard pixels keep the shaded background.
    light_field = cov[..., None] * light_true + (1.0 - cov[..., None]) * bg_true
    accum = f16(st.checker_accum(light_field, bg_true, phase=1))
    mat = u8(st.sheet_material(w, h, 1))
    out = run("semi_checker_resolve", {"accum": accum, "surface": mat},
              {"phase": 1, "opacity": 1.0})
    alpha = mat[..., 3:4].astype(np.float64)
    truth = bg_true * (1 - alpha) + mat[..., :3] * light_true * alpha
    edges = edge_mask(s["id"], cov)
    inside = cov > 0.5
    print("checkerboard, single layer (slides 39-40): cross reconstruction at full resolution")
    print(HEADER)
    row("surface lighting (under the surface)", out["light"][..., :3] - light_true, inside)
    row("  smooth pixels", out["light"][..., :3] - light_true, inside & ~edges)
    row("background", out["background"][..., :3] - bg_true)
    row("  smooth pixels", out["background"][..., :3] - bg_true, ~edges)
    row("  edge pixels", out["background"][..., :3] - bg_true, edges)
    row("blended result", out["color"][..., :3] - truth)
    print()
    return {"accum": accum[..., :3], "color": out["color"][..., :3], "truth": truth}


def bench_layers(run: Runner, w: int, h: int) -> dict:
    s = st.scene(w, h)
    lights = [s["light"]] + [st.sheet_light(w, h, k) for k in (1, 2, 3)]
    covs = [np.ones((h, w))] + [st.sheet_coverage(w, h, k) for k in (1, 2, 3)]
    solid = u8(s["albedo"])
    mats = {f"layer{k}": u8(st.sheet_material(w, h, k)) for k in (1, 2, 3)}
    edges = edge_mask(s["id"], *covs[1:])
    images = {}
    print("2x2 multi-layer patterns (slides 34-36): per-layer lighting and composite")
    print(HEADER)
    for pattern, (name, owners) in LAYER_PATTERNS.items():
        n = max(owners) + 1
        accum = f16(st.layered_accum(pattern, lights))
        out = run("semi_layers_resolve", {"accum": accum, "solid": solid, **mats},
                  {"pattern": pattern})
        truth = solid[..., :3] * lights[0]
        for k in range(1, n):
            a = mats[f"layer{k}"][..., 3:4].astype(np.float64)
            truth = truth * (1 - a) + a * mats[f"layer{k}"][..., :3] * lights[k]
        print(f" pattern {pattern}: {name}")
        for k in range(n):
            share = owners.count(k) * 25
            where = covs[k] > 0.5
            row(f"layer {k} lighting ({share}% of pixels)", out[f"light{k}"][..., :3] - lights[k], where)
        row("composite", out["color"][..., :3] - truth)
        row("  smooth pixels", out["color"][..., :3] - truth, ~edges)
        images[pattern] = (out["color"][..., :3], truth)
    print()
    return images


def upscale_inputs(w, h, color_lo, geom, oid, geom_lo, oid_lo) -> dict:
    return {"geom": rgba(geom), "obj_id": rgba(np.repeat(oid[..., None], 3, -1)),
            "color_lo": f16(color_lo), "geom_lo": rgba(geom_lo),
            "obj_id_lo": rgba(np.repeat(oid_lo[..., None], 3, -1))}


def scene_geometry(w, h):
    s = st.scene(w, h)
    return s, np.concatenate([s["normal"], s["depth"][..., None]], -1), s["id"]


def sheet_geometry(w, h):
    """The sheet's own G-buffer: its normal, a constant depth in front, id = coverage."""
    n = st.sheet_normal(w, h, 1)
    return np.concatenate([n, np.full((h, w, 1), 2.0)], -1), st.sheet_coverage(w, h, 1)


def bench_upscale(run: Runner, w: int, h: int) -> dict:
    s, geom, oid = scene_geometry(w, h)
    lo, geom_lo, oid_lo = scene_geometry(w // 2, h // 2)
    out = run("semi_bilateral_upscale",
              upscale_inputs(w, h, lo["color"], geom, oid, geom_lo, oid_lo))["color"]
    plain = bilinear_upscale(f16(lo["color"])[..., :3], (w, h))
    edges = edge_mask(oid)
    print("quarter-resolution background, upscaled to full resolution (slide 41)")
    print(HEADER)
    for label, img in (("bilateral (depth, id, normal tests)", out[..., :3]),
                       ("plain bilinear", plain)):
        row(label, img - s["color"])
        row("  smooth pixels", img - s["color"], ~edges)
        row("  object-id edge pixels", img - s["color"], edges)
    print()
    return {"lo": lo["color"], "plain": plain, "bilateral": out[..., :3], "truth": s["color"]}


def bench_shipped_path(run: Runner, w: int, h: int) -> None:
    """Quarter-res checkerboard accumulation -> cross reconstruction at quarter resolution ->
    bilateral upscale of both buffers -> blend at full resolution with the full-res material."""
    lw, lh = w // 2, h // 2
    s_lo, geom_lo, oid_lo = scene_geometry(lw, lh)
    s, geom, oid = scene_geometry(w, h)
    cov_lo = st.sheet_coverage(lw, lh, 1)[..., None]
    light_lo = cov_lo * st.sheet_light(lw, lh, 1) + (1 - cov_lo) * s_lo["color"]
    accum_lo = f16(st.checker_accum(light_lo, s_lo["color"], phase=1))
    mat_lo = u8(st.sheet_material(lw, lh, 1))
    rec = run("semi_checker_resolve", {"accum": accum_lo, "surface": mat_lo},
              {"phase": 1, "opacity": 1.0})
    bg = run("semi_bilateral_upscale", upscale_inputs(
        w, h, rec["background"], geom, oid, geom_lo, oid_lo))["color"][..., :3]
    sg, sid = sheet_geometry(w, h)
    sg_lo, sid_lo = sheet_geometry(lw, lh)
    light = run("semi_bilateral_upscale", upscale_inputs(
        w, h, rec["light"], sg, sid, sg_lo, sid_lo))["color"][..., :3]
    mat = u8(st.sheet_material(w, h, 1))
    a = mat[..., 3:4].astype(np.float64)
    result = bg * (1 - a) + a * mat[..., :3] * light
    light_true, bg_true = st.sheet_light(w, h, 1), s["color"]
    truth = bg_true * (1 - a) + a * mat[..., :3] * light_true
    inside = st.sheet_coverage(w, h, 1) > 0.5
    edges = edge_mask(oid, st.sheet_coverage(w, h, 1))
    print("the shipped path: 1/4-res checkerboard, reconstruct, bilateral upscale, blend")
    print(HEADER)
    row("surface lighting (under the surface)", light - light_true, inside)
    row("background", bg - bg_true)
    row("blended result", result - truth)
    row("  smooth pixels", result - truth, ~edges)
    print()



# -- pictures for docs/techniques.md ---------------------------------------
def _display(img: np.ndarray, zoom: int = 1) -> np.ndarray:
    """Linear HDR -> sRGB-ish 8-bit (clip, gamma 1/2.2); row 0 = pixel y 0 drawn at the bottom."""
    rgb = np.clip(np.asarray(img, np.float64)[..., :3], 0.0, 1.0) ** (1 / 2.2)
    rgb = np.kron(rgb, np.ones((zoom, zoom, 1)))
    return (np.round(rgb * 255.0)).astype(np.uint8)[::-1]


def _heat(err: np.ndarray, gain: float = 10.0) -> np.ndarray:
    """|error| x gain as black -> red -> yellow -> white (linear, so _display's gamma undone)."""
    e = np.clip(np.abs(err[..., :3]).max(-1) * gain, 0.0, 1.0) * 3.0
    rgb = np.stack([np.clip(e, 0, 1), np.clip(e - 1, 0, 1), np.clip(e - 2, 0, 1)], -1)
    return rgb ** 2.2


def _sheet(path, tiles, columns: int | None = None) -> str:
    """Label-over-tile grid of (label, uint8 image) -> PNG at path."""
    from PIL import Image, ImageDraw
    columns = columns or len(tiles)
    tw = max(t.shape[1] for _, t in tiles)
    th = max(t.shape[0] for _, t in tiles) + 14
    rows = -(-len(tiles) // columns)
    sheet = Image.new("RGB", (columns * tw + (columns - 1) * 4, rows * th + (rows - 1) * 4),
                      (255, 255, 255))
    draw = ImageDraw.Draw(sheet)
    for i, (label, tile) in enumerate(tiles):
        x, y = (i % columns) * (tw + 4), (i // columns) * (th + 4)
        draw.text((x + 2, y + 1), label, fill=(0, 0, 0))
        sheet.paste(Image.fromarray(tile), (x, y + 14))
    sheet.save(path, optimize=True)
    return str(path)


def write_pictures(folder, run: Runner, checker: dict, layers: dict, upscale: dict) -> list:
    from pathlib import Path
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    # G-buffer writes, 32x32 zoomed: the checkerboard and each pattern's layer positions.
    w = h = 32
    g = run("semi_checker_gbuffer", api.default_inputs("semi_checker_gbuffer", (w, h)), {"phase": 1})
    inp = api.default_inputs("semi_checker_gbuffer", (w, h))["surface_normal"]
    paths.append(_sheet(out / "semi_checker_gbuffer.png", [
        ("surface normal + coverage", _display(inp[..., :3] * 0.5 + 0.5 * inp[..., 3:], 6)),
        ("G-buffer normal (written)", _display(g["normal"], 6)),
        ("G-buffer albedo = 1", _display(g["albedo"], 6))]))
    full = {"surface_normal": np.dstack([np.zeros((8, 8, 2)), np.ones((8, 8, 2))]).astype(np.float32),
            "surface_specular": np.full((8, 8, 4), 0.5, np.float32)}
    colours = np.array([[0.35, 0.35, 0.35], [0.1, 0.35, 1.0], [1.0, 0.45, 0.05], [0.1, 0.8, 0.15]])
    tiles = []
    for pattern, (name, _) in LAYER_PATTERNS.items():
        owner = np.zeros((8, 8), int)
        for layer in (1, 2, 3):
            o = run("semi_layers_gbuffer", full, {"pattern": pattern, "layer": layer})
            owner[o["albedo"][..., 0] == 1.0] = layer
        tiles.append((name.split(" (")[0], _display(colours[owner] ** 2.2, 24)))
    paths.append(_sheet(out / "semi_layers_gbuffer.png", tiles))
    z = 4   # checkerboard crop zoom
    crop = checker["accum"][96:160, 96:160]
    paths.append(_sheet(out / "semi_checker_resolve.png", [
        ("accumulation (crop, x4)", _display(crop, z)),
        ("reconstructed + blended", _display(checker["color"])),
        ("full-resolution truth", _display(checker["truth"])),
        ("|error| x10", _display(_heat(checker["color"] - checker["truth"])))]))
    tiles = [(LAYER_PATTERNS[p][0], _display(c)) for p, (c, _) in layers.items()]
    tiles += [("|error| x10", _display(_heat(c - t))) for c, t in layers.values()]
    paths.append(_sheet(out / "semi_layers_resolve.png", tiles, columns=4))
    paths.append(_sheet(out / "semi_bilateral_upscale.png", [
        ("1/4-res input", _display(upscale["lo"], 2)),
        ("plain bilinear", _display(upscale["plain"])),
        ("bilateral", _display(upscale["bilateral"])),
        ("full-res truth", _display(upscale["truth"])),
        ("bilinear |error| x10", _display(_heat(upscale["plain"] - upscale["truth"]))),
        ("bilateral |error| x10", _display(_heat(upscale["bilateral"] - upscale["truth"])))],
        columns=3))
    return paths


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--size", type=int, default=256, help="square image size (even)")
    ap.add_argument("--backend", default="reference", choices=["reference", *sorted(targets())])
    ap.add_argument("--pictures", metavar="DIR",
                    help="also write the docs' pictures (docs/img/semi_*.png) to DIR")
    args = ap.parse_args(argv)
    w = h = args.size - args.size % 2
    run = Runner(args.backend)
    print(f"reconstruction error vs full resolution, {w}x{h}, evaluated by: {args.backend}\n")
    checker = bench_checker(run, w, h)
    layers = bench_layers(run, w, h)
    upscale = bench_upscale(run, w, h)
    bench_shipped_path(run, w, h)
    if args.pictures:
        for path in write_pictures(args.pictures, run, checker, layers, upscale):
            print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
