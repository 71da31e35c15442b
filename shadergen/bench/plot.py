"""PNG plots of error against time (matplotlib: the optional `plot` extra).

matplotlib because it is the maintained default for static PNGs from Python, on PyPI with
wheels for every platform here, and writes deterministic files when its metadata is off.
"""
from __future__ import annotations

import json
from pathlib import Path

from ..errors import fail

INSTALL = "pip install 'shadergen[plot]'  (matplotlib)"
TIME_FLOOR_MS = 1e-3


def available() -> bool:
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return False
    return True


def plot_name(case, knob: str) -> str:
    """<technique>.<knob>.png (a technique at its defaults), else
    <technique>.<material>.<slot>.<knob>.png: the validation report finds them by technique."""
    where = "" if case.material == "bench" else f"{case.material}.{case.slot}."
    return f"{case.technique.name}.{where}{knob}.png"


def plot(r, folder: Path) -> list[str]:
    """One PNG per (case, knob): error against time per target, the front joined, the
    default ringed. Returns the file names (plot_name)."""
    if not available():
        raise fail(f"--plot needs matplotlib, which is not installed: {INSTALL}",
                   code="E-plot")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for c in r.cases:
        for s in c.sweeps:
            fig, ax = plt.subplots(figsize=(5, 3.4), dpi=100)
            for n in sorted(s.points[0].time):
                # log axes: a time at or below 0 (noise under the empty pass) sits at the
                # axis' floor
                pts = [(max(p.time[n].median * 1e3, TIME_FLOOR_MS),
                        max(p.error[n]["max_abs"], 1e-9), p) for p in s.points]
                ax.scatter([x for x, _, _ in pts], [y for _, y, _ in pts], label=n, s=18)
                fr = sorted((x, y) for x, y, p in pts if p.on_front[n])
                ax.plot([x for x, _ in fr], [y for _, y in fr], lw=1)
                for x, y, p in pts:
                    ax.annotate(json.dumps(p.value), (x, y), fontsize=7, xytext=(3, 3),
                                textcoords="offset points")
                    if p.value == s.default:
                        ax.scatter([x], [y], s=90, facecolors="none", edgecolors="k", lw=0.8)
            ax.set_yscale("log")
            ax.set_xscale("log")
            ax.set_xlabel(f"pass time, ms ({r.size[0]}x{r.size[1]})")
            ax.set_ylabel(f"max_abs vs {s.knob} = {s.truth}")
            ax.set_title(f"{c.case.technique.name}: {s.knob} (ringed: default)", fontsize=9)
            ax.legend(fontsize=7)
            fig.tight_layout()
            name = plot_name(c.case, s.knob)
            fig.savefig(folder / name, metadata={"Software": None})
            plt.close(fig)
            out.append(name)
    return out


__all__ = ["INSTALL", "available", "plot"]
