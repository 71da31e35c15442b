"""`shadergen stress` output: one line per technique use, then the worst failures with the
exact inputs at the failing pixel and the command that reproduces them."""
from __future__ import annotations

import json
import math
from pathlib import Path

from . import StressReport


def _num(x) -> str:
    if x is None:
        return "-"
    return repr(x) if not isinstance(x, float) or not math.isfinite(x) else f"{x:.9g}"


def summary(rep: StressReport, command: str) -> str:
    lines = [f"{'use':34} {'technique':28} {'sets':>4} {'cases':>6} {'nan/inf':>8} "
             f"{'worst/tol':>9}  result"]
    for r in rep.results:
        nf = sum(r.nonfinite.values())
        worst = max(r.worst.values(), default=0.0)
        lines.append(f"{r.where:34} {r.technique:28} {r.sets:>4} {r.cases:>6} {nf:>8} "
                     f"{worst:>9.3g}  {'ok' if r.ok else f'FAIL ({len(r.failures)})'}")
        if r.skipped:
            lines.append("    skipped: " + "; ".join(f"{k}: {v}" for k, v in r.skipped.items()))
    return "\n".join(lines)


def worst_cases(rep: StressReport, command: str, limit: int = 10) -> str:
    """The `limit` worst failures, each with its parameter set, pixel, texels and a command
    that reruns that technique use with the same seed."""
    fails = sorted(rep.failures, key=lambda f: (-f.error, f.where, f.set_label))[:limit]
    out = []
    for f in fails:
        out.append(f"FAILED: {f.where} ({f.technique}) set '{f.set_label}' {f.check}"
                   f"{':' + f.output if f.output else ''}: {f.why}"
                   + (f" on {f.count} value(s)" if f.count else ""))
        if f.pixel:
            out.append(f"    pixel {f.pixel[0]},{f.pixel[1]} channel {f.channel}: got "
                       f"{_num(f.got)}, want {_num(f.want)} (error/scale {_num(f.error)})"
                       + (f"; case: {f.case}" if f.case else "; generated input"))
            for name, t in f.texels.items():
                out.append(f"    {name} = ({', '.join(_num(v) for v in t)})")
        out.append("    params: " + json.dumps(f.params, sort_keys=True))
        out.append(f"    reproduce: {command} --seed {f.seed}")
    if len(rep.failures) > limit:
        out.append(f"... and {len(rep.failures) - limit} more failure(s) (--json lists all)")
    return "\n".join(out)


def write_report(rep: StressReport, folder: str | Path) -> Path:
    """REPORT/stress.json (every failure with its inputs); returns its path."""
    from ..atomic import write_text
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "stress.json"
    write_text(path, json.dumps(rep.to_json(), indent=2, sort_keys=True) + "\n")
    return path
