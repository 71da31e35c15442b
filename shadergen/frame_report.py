"""`validate --frame --report DIR`: DIR/frame.html, DIR/frame.json and one picture per
resource (the chained reference, then each backend's chained result and its error heatmap
against the chain bound, side by side), so a reader sees where along a chain error appears.
Images use report.py's display mapping and heatmap scale."""
from __future__ import annotations

import html
import json
from pathlib import Path

import numpy as np

from .atomic import write_text
from .frame_validate import FrameReport
from .report import _CSS, Display, _slug, _status, heatmap, write_png

GAP = 4          # pixels between the panels of a resource's picture


def _picture(report: FrameReport, name: str, channels: int, bounds: dict) -> np.ndarray:
    ref = report.images["reference"][name]
    show = Display(ref, channels)
    panels = [show(ref)]
    for t in report.ran:
        panels += [show(report.images[t][name]),
                   heatmap(report.images[t][name], ref, bounds[t], channels)]
    h = max(p.shape[0] for p in panels)
    gap = np.full((h, GAP, 3), 255, np.uint8)
    padded = [np.pad(p, ((0, h - p.shape[0]), (0, 0), (0, 0)), constant_values=255)
              for p in panels]
    return np.concatenate([x for p in padded for x in (p, gap)][:-1], axis=1)


def write_frame_report(report: FrameReport, folder: str | Path) -> Path:
    from .catalog import techniques
    folder = Path(folder)
    (folder / "img").mkdir(parents=True, exist_ok=True)
    outs = {r: n for n, r in report.outputs.items()}
    heads = "".join(f"<th>{html.escape(t)}<br>isolated / chained (inputs off by)</th>"
                    for t in report.ran)
    rows = []
    for r in report.resources:
        channels = techniques()[r.technique].outputs[r.name.rsplit(".", 1)[1]].channels
        bounds = {t: r.tolerance + r.gain * r.input_error[t] for t in report.ran}
        img = f"img/{_slug(r.name)}.png"
        write_png(folder / img, _picture(report, r.name, channels, bounds))
        cells = "".join(f"<td>{r.isolated[t].max_abs:.2e} / {r.chained[t].max_abs:.2e} "
                        f"({r.input_error[t]:.1e})</td>" for t in report.ran)
        label = html.escape(r.name) + (f"<br>(output <b>{html.escape(outs[r.name])}</b>)"
                                       if r.name in outs else "")
        rows.append(f"<tr><td class=l>{label}</td><td class=l>{html.escape(r.technique)}</td>"
                    f"<td>{r.tolerance:.1e}</td><td>{r.gain:g}</td>{cells}"
                    f"<td>{_status(r.ok)}</td><td class=l>"
                    f"{html.escape(' <- '.join(r.chain) or 'externals')}</td>"
                    f'<td><img src="{img}" alt="{html.escape(r.name)}"></td></tr>')
    panels = ", ".join(["reference"] + [f"{t}, {t} error" for t in report.ran])
    devices = "".join(f"<li>{html.escape(t)}: {html.escape(d)}</li>"
                      for t, d in sorted(report.devices.items()))
    others = "".join(f"<li>{html.escape(t)}: {html.escape(s)}</li>"
                     for t, s in sorted(report.backends.items()) if s != "ok")
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>shadergen frame validation: {html.escape(report.scene)}</title><style>{_CSS}</style></head>
<body>
<h1>shadergen frame validation: scene {html.escape(report.scene)} {_status(report.ok)}</h1>
<p>{report.size[0]}&times;{report.size[1]} pixels, seed {report.seed}; passes in execution
order, each resource's chain in the last text column; pictures: {panels} (heatmaps against
the chain bound, docs/pack.md).</p>
<ul>{devices}{others}</ul>
<table><tr><th class=l>resource</th><th class=l>technique</th><th>tolerance</th><th>gain</th>
{heads}<th></th><th class=l>chained from</th><th></th></tr>{''.join(rows)}</table>
</body></html>
"""
    write_text(folder / "frame.json", json.dumps(report.to_json(), indent=2, sort_keys=True)
               + "\n")
    return write_text(folder / "frame.html", page)
