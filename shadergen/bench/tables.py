"""The benchmark as text: aligned tables for the terminal, Markdown for docs/bench.md."""
from __future__ import annotations

import json

from .core import BenchResult, CaseResult


def _v(value) -> str:
    """A setting as the DSL and the cost table spell it (true, 12, 0.5)."""
    return value if isinstance(value, str) else json.dumps(value)


def _ms(x: float) -> str:
    return f"{x * 1e3:.3g}"


def _rows_base(r: BenchResult, c: CaseResult) -> list[list[str]]:
    rows = [["target", "folded ms", "spread ms", "bound ms", "of bound", "uniform ms",
             "uniform/folded"]]
    for n, t in sorted(c.folded.items()):
        bound = c.bytes / r.bandwidth[n]
        u = c.uniform.get(n)
        rows.append([n, _ms(t.median), _ms(t.spread), _ms(bound),
                     f"{bound / t.median:.0%}" if t.median > 0 else "-",
                     _ms(u.median) if u else "-",
                     f"{u.median / t.median:.2f}x" if u and t.median > 0 else "-"])
    return rows


def _rows_sweep(s, names) -> list[list[str]]:
    head = [s.knob, "float64 max_abs"] + [h for n in names for h in
                                          (f"{n} ms", f"{n} max_abs", f"{n} front")]
    rows = [head]
    for p in s.points:
        mark = " (default)" if p.value == s.default else " (truth)" if p.value == s.truth else ""
        rows.append([f"{_v(p.value)}{mark}", f"{p.algorithmic['max_abs']:.3g}"] +
                    [x for n in names for x in
                     (_ms(p.time[n].median), f"{p.error[n]['max_abs']:.3g}",
                      "*" if p.on_front[n] else "")])
    return rows


def _against(s) -> str:
    if s.content:
        return (f"(a content knob: each setting's backend error against the float64 reference "
                f"at that setting; float64 max_abs: that setting's surface against {_v(s.truth)})")
    return f"against truth {_v(s.truth)}"


def _align(rows) -> str:
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    return "\n".join("  ".join(c.rjust(w) for c, w in zip(r, widths)) for r in rows)


def _md(rows) -> str:
    out = ["| " + " | ".join(rows[0]) + " |", "|" + "---|" * len(rows[0])]
    return "\n".join(out + ["| " + " | ".join(r) + " |" for r in rows[1:]])


def _front_note(s, names) -> str:
    if s.content:
        return (f"{s.knob} is content (each setting is another result): the front does not "
                f"rank it, default {s.knob} = {_v(s.default)} is the material's choice")
    off = [n for n in names if s.default_on_front(n) is False]
    if not off:
        return f"default {s.knob} = {_v(s.default)} is on the measured front on every target"
    why = s.why_default or "NO REASON DECLARED ([quality.%s] default_off_front)" % s.knob
    return f"default {s.knob} = {_v(s.default)} is off the front on {', '.join(off)}: {why}"


def text(r: BenchResult) -> str:
    out = [f"{r.size[0]}x{r.size[1]}, median of {r.repeat} after warm-up; bandwidth "
           + ", ".join(f"{n} {b / 1e9:.3g} GB/s" for n, b in sorted(r.bandwidth.items()))]
    for c in r.cases:
        out += ["", f"{c.case.name}  {c.case.technique.name}  ({c.bytes} bytes a pass)",
                _align(_rows_base(r, c))]
        for s in c.sweeps:
            names = sorted(s.points[0].time)
            out += [f"  {s.knob} {_against(s)} (* = Pareto front of time, error)",
                    _align(_rows_sweep(s, names)), "  " + _front_note(s, names)]
    return "\n".join(out)


def markdown(r: BenchResult, plots: dict | None = None) -> str:
    """One section per case: the base table, each sweep's table, its plot, its front note.
    `plots`: plot file name (plot.plot_name) -> its link."""
    from .plot import plot_name
    plots = plots or {}
    out = []
    for c in r.cases:
        out += [f"### {c.case.technique.name} (`{c.case.name}`)", "",
                f"{c.bytes:,} bytes read + written a pass; uniforms: "
                f"{', '.join(c.uniforms) or 'none (nothing to compare)'}.", "",
                _md(_rows_base(r, c)), ""]
        for s in c.sweeps:
            names = sorted(s.points[0].time)
            out += [f"`{s.knob}` {_against(s)} (`*`: on the Pareto front of "
                    f"time and error on that target):", "", _md(_rows_sweep(s, names)), "",
                    _front_note(s, names) + ".", ""]
            link = plots.get(plot_name(c.case, s.knob))
            if link:
                out += [f"![{c.case.technique.name} {s.knob}]({link})", ""]
    return "\n".join(out).rstrip() + "\n"
