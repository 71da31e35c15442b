"""A validation report people can look at: report.html + one PNG per case + report.json.

The summary is a triage list: every case's worst error as a fraction of its tolerance on a
log-scale bar, failures first, with links to the technique's benchmark plots (docs/bench.md)
in the folder `validate --bench-plots` names. Per case (material slot) one combined image: a
row per output (the reference, each backend, diff heatmaps of each backend vs the reference
and backend vs backend) and a row of inputs, with the metrics table and the tolerance's reason. One image a
case keeps the report light (at 64x64 the showcase's was 738 PNGs). Images are shown upright
(row 0 of the arrays is the bottom row).
Files are deterministic: same report -> same bytes (no timestamps; PNGs written here with
zlib, no imaging library needed).
"""
from __future__ import annotations

import html
import json
import math
import os
import re
import shutil
import struct
import zlib
from pathlib import Path

import numpy as np

from .atomic import write_text
from .metrics import Metrics, abs_diff
from .validate import CaseResult, Report

NONFINITE_RGB = (255, 0, 255)      # magenta: NaN/Inf where the reference is finite
OVER_RGB = (255, 32, 32)           # red: error over tolerance
HEAT_DECADES = 4                   # heatmap spans tolerance * 1e-4 .. tolerance


def write_png(path: Path, rgb: np.ndarray) -> None:
    """8-bit RGB PNG from an (H, W, 3) uint8 array, first row = top of the picture."""
    h, w, _ = rgb.shape
    raw = b"".join(b"\x00" + np.ascontiguousarray(rgb[y], np.uint8).tobytes() for y in range(h))

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + \
            struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2,
                                                                          0, 0, 0))
                     + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def _srgb(x: np.ndarray) -> np.ndarray:
    x = np.clip(x, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)


class Display:
    """One mapping from values to display colours, shared by the reference and every
    backend image of an output so that they compare by eye: signed data (normals) as
    0.5 + 0.5 x / scale, unsigned as x / scale, sRGB encoded; scale = the 99.5th percentile
    of the reference's |values| (HDR highlights clip instead of darkening everything)."""

    def __init__(self, reference: np.ndarray, channels: int):
        r = np.asarray(reference, np.float64)[..., :min(channels, 3)]
        finite = r[np.isfinite(r)]
        self.channels = min(channels, 3)
        self.signed = bool(finite.size and finite.min() < 0)
        scale = float(np.percentile(np.abs(finite), 99.5)) if finite.size else 1.0
        self.scale = scale if scale > 0 else 1.0

    def __call__(self, img: np.ndarray) -> np.ndarray:
        x = np.asarray(img, np.float64)[..., :self.channels]
        bad = ~np.isfinite(x).all(axis=-1)
        x = np.where(np.isfinite(x), x, 0.0) / self.scale
        x = 0.5 + 0.5 * x if self.signed else x
        if self.channels == 1:
            x = np.repeat(x, 3, axis=-1)
        elif self.channels == 2:
            x = np.concatenate([x, np.zeros(x.shape[:-1] + (1,))], -1)
        rgb = np.round(_srgb(x) * 255).astype(np.uint8)
        rgb[bad] = NONFINITE_RGB
        return rgb[::-1]                                 # upright: row 0 is the bottom


def heatmap(candidate: np.ndarray, reference: np.ndarray, tolerance: float,
            channels: int) -> np.ndarray:
    """Per-pixel largest error over the channels, on a log scale from tolerance * 1e-4
    (black) through blue and green to yellow at the tolerance; red over it, magenta where the
    candidate is NaN/Inf."""
    d = abs_diff(candidate, reference, channels)
    t = np.clip((np.log10(np.maximum(d, 1e-300) / tolerance) + HEAT_DECADES) / HEAT_DECADES,
                0, 1) if tolerance > 0 else (d > 0).astype(float)
    stops = np.array([[0, 0, 0], [20, 40, 160], [0, 170, 170], [60, 200, 60], [250, 230, 40]],
                     float)
    pos = t * (len(stops) - 1)
    i = np.minimum(pos.astype(int), len(stops) - 2)
    f = (pos - i)[..., None]
    rgb = np.round(stops[i] * (1 - f) + stops[i + 1] * f).astype(np.uint8)
    rgb[(d > tolerance) & np.isfinite(d)] = OVER_RGB
    rgb[~np.isfinite(d)] = NONFINITE_RGB
    return rgb[::-1]


def _slug(s: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", s)


def _fmt(x) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "inf" if x == math.inf else "-"
    return f"{x:.3g}"


GAP = 2                            # pixels between the tiles of a case's image
GAP_RGB = (128, 128, 128)


def _case_tiles(case: CaseResult) -> list[tuple[str, str, np.ndarray]]:
    """(row, key, upright RGB) of every picture of the case: per output the reference,
    each backend, |backend - reference| and |a - b| heatmaps; then the inputs."""
    tiles = []
    tol = {b.target: m.tolerance for b in case.backends for m in b.metrics.values()}
    for o, ch in case.channels.items():
        if o not in case.reference:
            continue
        ref = case.reference[o]
        show = Display(ref, ch)
        tiles.append((o, "reference", show(ref)))
        ran = [b for b in case.backends if o in b.outputs]
        tiles += [(o, b.target, show(b.outputs[o])) for b in ran]
        tiles += [(o, f"diff:{b.target}", heatmap(b.outputs[o], ref, tol[b.target], ch))
                  for b in ran]
        for key, m in case.cross.items():
            pair, out_name = key.rsplit(":", 1)
            if out_name != o:
                continue
            a, b = pair.split("~")
            oa = next(x.outputs[o] for x in case.backends if x.target == a)
            ob = next(x.outputs[o] for x in case.backends if x.target == b)
            d = np.maximum(abs_diff(oa, ob, ch), abs_diff(ob, oa, ch))
            tiles.append((o, f"diff:{pair}", heatmap(d[..., None], np.zeros_like(d)[..., None],
                                                     m.tolerance, 1)))
    # "_inputs": no identifier (output name) starts with '_'
    tiles += [("_inputs", name, Display(arr, 3)(arr)) for name, arr in case.inputs.items()]
    return tiles


def _case_images(case: CaseResult, path: Path, rel: str) -> dict:
    """Write the case's one PNG (a grid: a row per output, a row of inputs); return
    {"file": rel, "tiles": {row: {key: [x, y, w, h]}}} (boxes in the PNG, top-left origin)."""
    tiles = _case_tiles(case)
    rows = list(dict.fromkeys(r for r, _, _ in tiles))
    th = max((t.shape[0] for _, _, t in tiles), default=1)
    tw = max((t.shape[1] for _, _, t in tiles), default=1)
    cols = max((sum(1 for r, _, _ in tiles if r == row) for row in rows), default=1)
    sheet = np.empty((len(rows) * (th + GAP) - GAP if rows else 1,
                      cols * (tw + GAP) - GAP, 3), np.uint8)
    sheet[...] = GAP_RGB
    boxes: dict[str, dict[str, list[int]]] = {}
    for row_i, row in enumerate(rows):
        for col, (_, key, rgb) in enumerate(t for t in tiles if t[0] == row):
            y, x = row_i * (th + GAP), col * (tw + GAP)
            sheet[y:y + rgb.shape[0], x:x + rgb.shape[1]] = rgb
            boxes.setdefault(row, {})[key] = [x, y, int(rgb.shape[1]), int(rgb.shape[0])]
    write_png(path, sheet)
    return {"file": rel, "tiles": boxes}


def worst_ratio(case: CaseResult) -> float | None:
    """The case's largest error as a fraction of its tolerance (None: nothing compared)."""
    ms = [m for b in case.backends for m in b.metrics.values()] + list(case.cross.values())
    ratios = [math.inf if (m.nan or m.inf) else m.max_abs / m.tolerance
              for m in ms if m.tolerance and m.tolerance > 0]
    return max(ratios) if ratios else None


BAR_DECADES = (-6, 2)              # the summary bar spans 1e-6 .. 1e2 of the tolerance


def _bar(ratio: float | None) -> str:
    """An inline log-scale bar of error / tolerance; the tick is the tolerance."""
    if ratio is None:
        return "<td class=l>-</td>"
    lo, hi = BAR_DECADES
    f = 1.0 if not math.isfinite(ratio) else \
        min(max((math.log10(max(ratio, 1e-300)) - lo) / (hi - lo), 0.0), 1.0)
    tick = -lo / (hi - lo)
    colour = "#c00" if ratio > 1 else "#2a8a3a"
    return (f'<td class=l><span class="bar"><span style="width:{f:.1%};background:{colour}">'
            f'</span><i style="left:{tick:.1%}"></i></span> {_fmt(ratio)}</td>')


def bench_plots(technique: str, plots: Path | None, report_folder: Path) -> list[str]:
    """Links (relative to the report) to the technique's `shadergen bench --plot` PNGs in
    `plots` (plot.plot_name: <technique>.[...].<knob>.png), where there are any."""
    if plots is None or not Path(plots).is_dir():
        return []
    return [os.path.relpath(p.resolve(), report_folder.resolve()).replace(os.sep, "/")
            for p in sorted(Path(plots).glob(f"{technique}.*.png"))]


_CSS = """
body { font: 14px/1.4 system-ui, sans-serif; margin: 24px; color: #222; }
table { border-collapse: collapse; margin: 8px 0 16px; }
th, td { border: 1px solid #ccc; padding: 2px 8px; text-align: right; }
th { background: #f3f3f3; } td.l, th.l { text-align: left; }
.ok { color: #07702a; font-weight: 600; } .fail { color: #c00; font-weight: 700; }
.skip { color: #886600; }
figure { display: inline-block; margin: 4px 8px 8px 0; vertical-align: top; }
figure img { width: 192px; image-rendering: pixelated; border: 1px solid #999;
             background: #000; }
figure.small img { width: 96px; }
figcaption { font-size: 12px; text-align: center; }
.bar { display: inline-block; position: relative; width: 160px; height: 10px;
       background: #eee; vertical-align: middle; }
.bar span { display: block; height: 10px; }
.bar i { position: absolute; top: -2px; width: 1px; height: 14px; background: #000; }
img.sheet { image-rendering: pixelated; border: 1px solid #999; max-width: 100%; }
.legend span { display: inline-block; width: 14px; height: 14px; vertical-align: middle; }
pre { background: #f7f7f7; padding: 6px; white-space: pre-wrap; max-width: 1000px; }
"""


def _status(ok: bool) -> str:
    return '<span class="ok">ok</span>' if ok else '<span class="fail">FAIL</span>'


def _metrics_row(label: str, output: str, m: Metrics) -> str:
    cells = [m.max_abs, m.max_rel, m.rmse, m.psnr, m.ulp_p50, m.ulp_p99, m.ulp_max]
    return (f"<tr><td class=l>{html.escape(label)}</td><td class=l>{html.escape(output)}</td>"
            + "".join(f"<td>{_fmt(x)}</td>" for x in cells)
            + f"<td>{m.nan}</td><td>{m.inf}</td><td>{m.over:.2%}</td><td>{_fmt(m.tolerance)}</td>"
            f"<td>{_status(m.ok)}</td></tr>")


_HEAD = ("<tr><th class=l>backend</th><th class=l>output</th><th>max abs</th><th>max rel</th>"
         "<th>RMSE</th><th>PSNR dB</th><th>ULP p50</th><th>ULP p99</th><th>ULP max</th>"
         "<th>NaN</th><th>Inf</th><th>over tol</th><th>tol</th><th></th></tr>")


def _fig(src: str, caption: str, cls: str = "") -> str:
    c = f' class="{cls}"' if cls else ""
    return (f'<figure{c}><img src="{html.escape(src)}" alt="{html.escape(caption)}">'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>")


def _case_html(case: CaseResult, images: dict, anchor: str) -> str:
    parts = [f'<h2 id="{anchor}">{html.escape(case.material)}.{html.escape(case.slot)}: '
             f"{html.escape(case.technique)} {_status(case.ok)}</h2>",
             f"<p>category {html.escape(case.category)}; parameters "
             f"<code>{html.escape(json.dumps(case.params, sort_keys=True))}</code></p>"]
    if case.error:
        parts.append(f'<p class="fail">{html.escape(case.error)}</p>')
    for b in case.backends:
        if b.status in ("skipped", "error"):
            cls = "skip" if b.status == "skipped" else "fail"
            parts.append(f'<p class="{cls}">{html.escape(b.target)}: {b.status.upper()}: '
                         f"</p><pre>{html.escape(b.reason)}</pre>")
            if b.log:      # the compiler's whole log; the reason holds its first errors
                parts.append(f"<details><summary>{html.escape(b.target)}: compiler log"
                             f"</summary><pre>{html.escape(b.log)}</pre></details>")
    rows = [_metrics_row(f"{b.target} vs reference", o, m)
            for b in case.backends for o, m in b.metrics.items()]
    rows += [_metrics_row(f"{b.target} hardware filter vs reference"
                          + ("" if b.hardware_gated else f" ({b.filter_label}, measured)"),
                          o, m)
             for b in case.backends for o, m in b.hardware.items()]
    rows += [_metrics_row(k.rsplit(":", 1)[0], k.rsplit(":", 1)[1], m)
             for k, m in case.cross.items()]
    if rows:
        parts.append("<table>" + _HEAD + "".join(rows) + "</table>")
    if case.tolerance_reason:
        parts.append(f"<details><summary>why this tolerance</summary><pre>"
                     f"{html.escape(case.tolerance_reason)}</pre></details>")
    if images.get("tiles"):
        rows = "".join(f"<li>{html.escape('inputs' if row == '_inputs' else 'output ' + row)}: "
                       + ", ".join(html.escape("reference (float64)" if k == "reference" else
                                               f"|{k[5:]}| error" if k.startswith("diff:")
                                               else k) for k in keys) + "</li>"
                       for row, keys in images["tiles"].items())
        parts.append(f'<img class="sheet" src="{html.escape(images["file"])}" alt="'
                     f'{html.escape(case.material)}.{html.escape(case.slot)} images">'
                     f"<p>rows, left to right:</p><ul>{rows}</ul>")
    return "\n".join(parts)


def write_report(report: Report, folder: str | Path, bench: str | Path | None = None) -> Path:
    """Write folder/report.html, folder/report.json and folder/img/*.png; returns the
    HTML's path. `bench`: a folder of bench plots the summary links each case to."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    for stale in (folder / "img").glob("[0-9][0-9][0-9]-*"):    # a previous report's images
        shutil.rmtree(stale) if stale.is_dir() else stale.unlink()
    data = report.to_json(timings=False)          # deterministic files
    sections, index = [], []
    for i, (case, cj) in enumerate(zip(report.cases, data["cases"])):
        anchor = _slug(f"{case.material}.{case.slot}")
        rel = f"img/{i:03d}-{anchor}.png"
        images = _case_images(case, folder / rel, rel)
        cj["images"] = images
        sections.append(_case_html(case, images, anchor))
        ratio = worst_ratio(case)
        links = " ".join(f'<a href="{html.escape(p)}">{html.escape(p.rsplit(".", 2)[-2])}</a>'
                         for p in bench_plots(case.technique, bench, folder))
        index.append((case.ok, -(ratio if ratio is not None else -1), i,
                      f'<tr><td>{_status(case.ok)}</td><td class=l><a href="#{anchor}">'
                      f"{html.escape(case.material)}.{html.escape(case.slot)}</a></td>"
                      f"<td class=l>{html.escape(case.technique)}</td><td class=l>"
                      f"{html.escape(case.category)}</td>{_bar(ratio)}<td class=l>"
                      f"{links or '-'}</td></tr>"))
    devices = "".join(f"<li>{html.escape(t)}: {html.escape(d)}</li>"
                      for t, d in sorted(report.devices.items()))
    skipped = "".join(f'<li class="skip">{html.escape(t)} skipped: {html.escape(r)}</li>'
                      for t, r in sorted(report.skipped.items()))
    legend = ('<p class="legend">error heatmaps: log scale, <span style="background:#000">'
              '</span> &le; tol&times;1e-4, <span style="background:#1428a0"></span> '
              '<span style="background:#00aaaa"></span> <span style="background:#3cc83c">'
              '</span> <span style="background:#fae628"></span> = tolerance, '
              '<span style="background:#ff2020"></span> over tolerance, '
              '<span style="background:#ff00ff"></span> NaN/Inf</p>')
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>shadergen validation: {html.escape(report.scene)}</title><style>{_CSS}</style></head>
<body>
<h1>shadergen validation: scene {html.escape(report.scene)} {_status(report.ok)}</h1>
<p>{report.size[0]}&times;{report.size[1]} pixels, seed {report.seed},
{len(report.cases)} case(s), {report.ran} backend run(s).</p>
<ul>{devices}{skipped}</ul>
{legend}
<p>Cases, failures first, then by worst error against tolerance (the bar: log scale
1e{BAR_DECADES[0]} .. 1e+{BAR_DECADES[1]} of the tolerance, the tick at the tolerance; NaN/Inf fill
it); bench: the technique's error-against-time plots (docs/bench.md).</p>
<table><tr><th></th><th class=l>material.slot</th><th class=l>technique</th>
<th class=l>category</th><th class=l>worst error / tolerance</th><th class=l>bench</th></tr>
{''.join(row for *_, row in sorted(index))}</table>
{''.join(f'<section>{s}</section>' for s in sections)}
</body></html>
"""
    write_text(folder / "report.json", json.dumps(data, indent=2, sort_keys=True) + "\n")
    return write_text(folder / "report.html", page)
