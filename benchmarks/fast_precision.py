"""precision = fast on OpenCL: the measured error of the builtins it turns into native_*
(targets/opencl/prelude.j2, SG_FAST) under -cl-fast-relaxed-math, against the same parity
suite (shadergen/parity.py: float64 references of float32 inputs, ULPs at the reference)
that docs/precision.md's table uses for high. OpenCL C 1.2 s6.12.2 leaves native_* accuracy
implementation-defined, so there is no bound to score against: this measures it.

    .venv/bin/python benchmarks/fast_precision.py      # prints a markdown table
"""
from __future__ import annotations

import dataclasses

from shadergen import parity, precision_modes
from shadergen.target import targets

NATIVE = ["sin", "cos", "tan", "exp", "exp2", "log", "log2", "sqrt", "inversesqrt", "pow"]


def fast_target(t):
    """`t` building its parity sources as a fast pack's host does: the mode's build options
    and its defines (as -D, the way the runner passes defines)."""
    opts = precision_modes.build_options(t, "fast") + [
        f"-D {d}" for d in precision_modes.defines("fast")]
    return dataclasses.replace(t, options={**t.options, "build_options": opts})


def main() -> None:
    t = targets()["opencl"]
    high, dev = parity.run_suite(["opencl"], NATIVE)
    fast, _ = parity.run_suite(["opencl"], NATIVE, override={"opencl": fast_target(t)})
    print(f"device: {dev['opencl']}\n")
    print("| function | domain scored | high: max ULP (vec4 / scalar) | fast: max ULP (vec4 / scalar) | high: max abs, \\|x\\| <= 100 | fast: max abs, \\|x\\| <= 100 |")
    print("|---|---|---|---|---|---|")
    ang = lambda r: f"{r.max_abs['opencl']:.2g}" if r.builtin.abs_where else "-"  # noqa: E731
    for h, f in zip(high, fast):
        forms = lambda r: " / ".join(f"{r.by_form['opencl'][k]:.3g}"  # noqa: E731
                                     for k in ("vec4", "scalar") if k in r.by_form["opencl"])
        print(f"| `{h.builtin.call}` | {h.builtin.domain.split(';')[0]} | {forms(h)} | "
              f"{forms(f)} | {ang(h)} | {ang(f)} |")

if __name__ == "__main__":
    main()
