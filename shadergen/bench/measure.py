"""Run time of a pass alone and the device's memory bandwidth, from the runners' pass timers.

On CPU drivers a pass is the median wall time of draw/dispatch + finish less the median of an
empty pass of the same size and outputs (their device timers mislead: issue #19); on GPUs the
device's own clock (GL timer queries, OpenCL profiling events). The spread is the
interquartile range of the pass's samples: robust to the odd sample another process spoils.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..runners import Runner, RunRequest

# The bandwidth probe runs at least this size: big enough that the copy, not the dispatch,
# dominates on a CPU driver.
MIN_PROBE_PIXELS = 1024 * 1024


@dataclass(frozen=True)
class Timing:
    median: float           # seconds, net of the empty pass where method says so
    spread: float           # interquartile range of the samples, seconds
    method: str
    repeat: int

    def to_json(self) -> dict:
        return {"median_ms": self.median * 1e3, "spread_ms": self.spread * 1e3,
                "method": self.method, "repeat": self.repeat}


def time_pass(runner: Runner, req: RunRequest, repeat: int, warmup: int = 2) -> Timing:
    t = runner.time_pass(req, repeat, warmup)
    samples = np.asarray(t.samples)
    base = float(np.median(t.empty)) if t.empty else 0.0
    q1, q3 = np.percentile(samples, [25, 75])
    return Timing(float(np.median(samples)) - base, float(q3 - q1), t.method, repeat)


ROUNDS = 3          # settings compared are timed in alternating rounds (time_passes)


def time_passes(runner: Runner, reqs: list[RunRequest], repeat: int) -> list[Timing]:
    """Time several passes that are to be compared, in ROUNDS alternating rounds of about
    repeat / ROUNDS runs each (after a warm-up in the first), pooling each pass's samples:
    a change of the machine's load during the measurement then hits all of them alike."""
    per = max(1, -(-repeat // ROUNDS))
    pooled = [([], []) for _ in reqs]
    for rnd in range(ROUNDS if repeat > 1 else 1):
        for req, (samples, empty) in zip(reqs, pooled):
            t = runner.time_pass(req, per, 2 if rnd == 0 else 0)
            samples += t.samples
            empty += t.empty
            method = t.method
    out = []
    for samples, empty in pooled:
        q1, q3 = np.percentile(samples, [25, 75])
        base = float(np.median(empty)) if empty else 0.0
        out.append(Timing(float(np.median(samples)) - base, float(q3 - q1), method,
                          len(samples)))
    return out


# Bytes of one RGBA texel in each stored format (RGBA8, RGBA16F, RGBA32F).
TEXEL_BYTES = {"unorm8": 4, "float16": 8, "float32": 16}


def pass_bytes(req: RunRequest) -> int:
    """What the pass must read and write as the runners store it: every input texel once,
    in its declared format, every output texel once (RGBA float32)."""
    w, h = req.size
    return sum(a.shape[0] * a.shape[1] * TEXEL_BYTES[req.formats.get(n, "float32")]
               for n, a in req.textures.items()) + len(req.outputs) * w * h * 16


def bandwidth(runner: Runner, size: tuple[int, int], repeat: int) -> tuple[float, Timing]:
    """Bytes per second of the runner's copy probe at `size` (at least MIN_PROBE_PIXELS)."""
    w, h = size
    while w * h < MIN_PROBE_PIXELS:
        w, h = w * 2, h * 2
    req = runner.copy_request((w, h))
    t = time_pass(runner, req, repeat)
    return pass_bytes(req) / max(t.median, 1e-9), t
