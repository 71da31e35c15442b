"""A validation report people can look at: report.html + PNG images + report.json.

Per case (material slot) and output: the reference image, each backend's image, and diff
heatmaps (each backend vs the reference, and backend vs backend), with the metrics table and
the tolerance's reason. Images are shown upright (row 0 of the arrays is the bottom row).
Files are deterministic: same report -> same bytes (no timestamps; PNGs written here with
zlib, no imaging library needed).
"""
from __future__ import annotations

import html
import json
import math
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


def _case_images(case: CaseResult, folder: Path, rel: str) -> dict:
    """Write the case's PNGs; return {output: {"reference": path, "<target>": path,
    "diff:<target>": path, "diff:<a>~<b>": path}} with paths relative to the report."""
    out: dict[str, dict[str, str]] = {}
    tol = {b.target: m.tolerance for b in case.backends for m in b.metrics.values()}
    for o, ch in case.channels.items():
        if o not in case.reference:
            continue
        ref = case.reference[o]
        show = Display(ref, ch)
        imgs = out.setdefault(o, {})

        def put(key: str, rgb: np.ndarray) -> None:
            name = f"{_slug(o)}.{_slug(key.replace(':', '-').replace('~', '-vs-'))}.png"
            write_png(folder / name, rgb)
            imgs[key] = f"{rel}/{name}"
        put("reference", show(ref))
        ran = [b for b in case.backends if o in b.outputs]
        for b in ran:
            put(b.target, show(b.outputs[o]))
        for b in ran:
            put(f"diff:{b.target}", heatmap(b.outputs[o], ref, tol[b.target], ch))
        for key, m in case.cross.items():
            pair, out_name = key.rsplit(":", 1)
            if out_name != o:
                continue
            a, b = pair.split("~")
            oa = next(x.outputs[o] for x in case.backends if x.target == a)
            ob = next(x.outputs[o] for x in case.backends if x.target == b)
            d = np.maximum(abs_diff(oa, ob, ch), abs_diff(ob, oa, ch))
            put(f"diff:{pair}", heatmap(d[..., None], np.zeros_like(d)[..., None],
                                        m.tolerance, 1))
    for name, arr in case.inputs.items():    # "in-": no identifier (output name) has a '-'
        out.setdefault("_inputs", {})[name] = f"{rel}/in-{_slug(name)}.png"
        write_png(folder / f"in-{_slug(name)}.png", Display(arr, 3)(arr))
    return out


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
    for o in case.channels:
        imgs = images.get(o, {})
        if not imgs:
            continue
        parts.append(f"<h3>output {html.escape(o)}</h3><div>")
        parts += [_fig(src, "reference (float64)" if key == "reference" else
                       f"|{key[5:]}| error" if key.startswith("diff:") else key)
                  for key, src in imgs.items()]
        parts.append("</div>")
    if images.get("_inputs"):
        parts.append("<h3>inputs</h3><div>" + "".join(
            _fig(src, name, "small") for name, src in images["_inputs"].items()) + "</div>")
    return "\n".join(parts)


def write_report(report: Report, folder: str | Path) -> Path:
    """Write folder/report.html, folder/report.json and folder/img/**.png; returns the
    HTML's path."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    for stale in (folder / "img").glob("[0-9][0-9][0-9]-*"):    # a previous report's images
        shutil.rmtree(stale)
    data = report.to_json(timings=False)          # deterministic files
    sections, index = [], []
    for i, (case, cj) in enumerate(zip(report.cases, data["cases"])):
        anchor = _slug(f"{case.material}.{case.slot}")
        rel = f"img/{i:03d}-{anchor}"
        images = _case_images(case, folder / rel, rel)
        cj["images"] = images
        sections.append(_case_html(case, images, anchor))
        index.append(f'<tr><td class=l><a href="#{anchor}">{html.escape(case.material)}.'
                     f"{html.escape(case.slot)}</a></td><td class=l>{html.escape(case.technique)}"
                     f"</td><td class=l>{html.escape(case.category)}</td><td>{_status(case.ok)}"
                     "</td></tr>")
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
<table><tr><th class=l>material.slot</th><th class=l>technique</th><th class=l>category</th>
<th></th></tr>{''.join(index)}</table>
{''.join(f'<section>{s}</section>' for s in sections)}
</body></html>
"""
    write_text(folder / "report.json", json.dumps(data, indent=2, sort_keys=True) + "\n")
    return write_text(folder / "report.html", page)
