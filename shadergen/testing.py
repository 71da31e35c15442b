"""Helpers for tests of techniques and targets, shadergen's own and a studio's: a backend that
cannot start makes the test *skip* with the reason, never pass silently.

    from shadergen.testing import runner_for, every_target
    @pytest.mark.parametrize("target", every_target())
    def test_x(target):
        runner = runner_for(target)
"""
from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pytest

from .runners import BackendUnavailable, get_runner
from .target import targets

# The checkout's examples (tests run from a checkout; the wheel ships no examples).
ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def require_runner(name: str):
    """The runner `name` (a target.toml `runner`), or pytest.skip('skipped: <why>') when it
    cannot start here."""
    try:
        return get_runner(name)
    except BackendUnavailable as e:
        pytest.skip(f"{name} backend unavailable: {e}")


def runner_for(target):
    """The runner of `target` (a Target or a target name), or pytest.skip with the reason."""
    from .target import targets
    t = targets()[target] if isinstance(target, str) else target
    return require_runner(t.runner)


def every_target() -> list[str]:
    """Every target's name (sorted): what a test covering every backend parametrizes over."""
    from .target import targets
    return sorted(targets())


def strict_or_skip(fn, *args):
    """Run a strict check (shadergen.strict), skipping with the reason when its tool is
    missing here."""
    from .strict import ToolMissing
    try:
        return fn(*args)
    except ToolMissing as e:
        pytest.skip(str(e))


def planted_strict_failure(target: str, body: str, functions: str = "") -> str:
    """The strict check's log for a dialect body that must fail on `target` (asserted)."""
    from .render import render_source
    from .strict import check_source
    from .target import targets
    t = targets()[target]
    src = render_source(t, body, "sg_planted", textures=["tex"], outputs=["out"],
                        functions=functions)
    r = strict_or_skip(check_source, t, src, "planted")
    assert not r.ok, f"planted error passed {target}'s strict check"
    return r.log


def row(*columns):
    """A 1-row texture: column i holds the vec4 columns[i] (short tuples padded with 0)."""
    import numpy as np
    a = np.zeros((1, len(columns), 4), np.float32)
    for i, c in enumerate(columns):
        a[0, i, :len(c)] = c
    return a


def run_body(target: str, body: str, textures: dict, size=None, filters=None, stage=None,
             functions: str = ""):
    """Execute a dialect body on `target` exactly as a technique is rendered (prelude,
    [rename], entry point, literal suffixes); returns output r as (H, W, 4) float32."""
    import numpy as np
    from .render import render_source
    from .runners.base import RunRequest
    from .target import targets
    t = targets()[target]
    runner = runner_for(t)
    textures = {k: np.ascontiguousarray(v, np.float32) for k, v in textures.items()}
    if size is None:
        first = next(iter(textures.values()))
        size = (first.shape[1], first.shape[0])
    src = render_source(t, body, "sg_test", textures=list(textures), outputs=["r"],
                        functions=functions, stage=stage)
    req = RunRequest(src, "sg_test", size, textures, filters=filters or {}, outputs=["r"],
                     options=list(t.options.get("build_options", [])), stage=stage or t.stage)
    return runner.run(req)["r"]


# ---- the conventions every runner follows (a target's test_runner.py checks its own) -------
# Odd, not square, not a multiple of a work-group size.
CONVENTION_SIZE = (13, 7)


def convention_request(source: str, stage: str = ""):
    """A request for a hand-written probe `source` of the runner conventions: inputs `inp`
    (nearest) and `lin` (linear, values on a 1/64 grid so half-texel weights are exact),
    uniform u_gain = 2, outputs a, b, c (entry `k` where the language names one). The probe
    computes a = inp at the pixel * u_gain; b = lin sampled at uv = (pixel + (1, 0.5)) / size,
    half a texel right of the centre; c = (inp at pixel + (3, 0) clamped to the edge, x, y, 1)."""
    import numpy as np
    from .runners.base import RunRequest
    w, h = CONVENTION_SIZE
    rng = np.random.default_rng(7)
    inp = rng.uniform(0, 1, (h, w, 4)).astype(np.float32)
    lin = np.round(rng.uniform(0, 1, (h, w, 4)) * 64).astype(np.float32) / 64
    return RunRequest(source=source, entry="k", size=(w, h), textures={"inp": inp, "lin": lin},
                      filters={"inp": "nearest", "lin": "linear"},
                      uniforms={"u_gain": ("float", 2.0)}, outputs=["a", "b", "c"],
                      stage=stage)


def convention_expected(req) -> dict:
    """What every runner must return for convention_request(): row 0 = pixel y 0, texel
    centres at +0.5, clamp to edge, bilinear between x and x + 1."""
    import numpy as np
    w, h = req.size
    inp, lin = req.textures["inp"], req.textures["lin"]
    xs = np.arange(w)
    right = np.minimum(xs + 1, w - 1)
    ys, xx = np.mgrid[0:h, 0:w]
    return {"a": inp * 2.0, "b": 0.5 * (lin + lin[:, right]),
            "c": np.stack([inp[:, np.minimum(xs + 3, w - 1), 0], xx, ys, np.ones_like(xx)], -1)}


def assert_conventions(out: dict, req) -> None:
    """`out` (a runner's result for convention_request) follows the conventions: nearest and
    coordinates exact; bilinear within 1/256 (8-bit fixed-point weights on some hardware,
    exact on llvmpipe and PoCL at a half-texel)."""
    import numpy as np
    w, h = req.size
    exp = convention_expected(req)
    for o in "abc":
        assert out[o].shape == (h, w, 4) and out[o].dtype == np.float32
        np.testing.assert_allclose(out[o], exp[o], atol=1 / 256 if o == "b" else 0, err_msg=o)


@functools.cache
def example_report(example: str, backend: str):
    """`api.validate_file` of examples/<example> on one backend, once per test process."""
    from . import api
    return api.validate_file(EXAMPLES / example, backends=[backend])


def assert_example_validates(example: str, technique: str, backend: str) -> None:
    """Every material of examples/<example> that uses `technique` passes on `backend`."""
    require_runner(targets()[backend].runner)
    cases = [c for c in example_report(example, backend).cases if c.technique == technique]
    assert cases, f"examples/{example} does not use {technique}"
    for c in cases:
        (b,) = c.backends
        assert b.status == "ok", (c.material, b.status, b.reason,
                                  {k: m.max_abs for k, m in b.metrics.items()})


def run_on(technique: str, inputs: dict, params: dict, backend: str) -> dict:
    """`api.run_technique` on `backend` (skipped where its runner cannot start), the inputs
    taken in the technique's declaration order (the kernel's argument order)."""
    from . import api
    from .catalog import techniques
    require_runner(targets()[backend].runner)
    ordered = {n: inputs[n] for n in techniques()[technique].inputs}
    return api.run_technique(technique, ordered, params, backend=backend)


def rgba(rgb, a=1.0) -> np.ndarray:
    """(H, W, 3) colour plus a constant alpha, float32: a hand-made input."""
    rgb = np.asarray(rgb, np.float32)
    return np.concatenate([rgb, np.full(rgb.shape[:2] + (1,), a, np.float32)], -1)



# ---- targets that emit only some techniques (target.toml `techniques`) ----------------------
def not_emitted(technique: str, target: str) -> str | None:
    """Why `target` runs no `technique` (it has no form of it: Target.emits), or None."""
    t = targets().get(target)
    if t is None or t.emits(technique):
        return None
    return (f"target {target} has no form of {technique} (targets/{t.folder.name}/"
            f"target.toml `techniques`)")


def skip_unemitted(config, items) -> None:
    """pytest_collection_modifyitems helper (the checkout's conftest.py calls it): a test
    parametrized over a target (`target` / `backend`) and a technique (a `technique` / `tech`
    parameter, else the techniques/<name>/ folder holding the test) is deselected where that
    target does not emit that technique (not_emitted): there is nothing to run. So a target
    with a form of only some techniques needs no change to the tests written for every
    target; pytest's summary counts them ("N deselected")."""
    from .catalog import techniques
    names = set(techniques())
    keep, dropped = [], []
    for item in items:
        params = getattr(getattr(item, "callspec", None), "params", {})
        target = params.get("target", params.get("backend"))
        technique = params.get("technique", params.get("tech"))
        if isinstance(target, str) and not isinstance(technique, str):
            parts = Path(str(item.fspath)).parts
            technique = next((parts[i + 1] for i, p in enumerate(parts[:-1])
                              if p == "techniques" and parts[i + 1] in names), None)
        if isinstance(target, str) and technique and not_emitted(technique, target):
            dropped.append(item)
        else:
            keep.append(item)
    if dropped:
        config.hook.pytest_deselected(items=dropped)
        items[:] = keep


def use_file(pack: Path, use: str) -> Path:
    """The file of a use's program in a built pack, the use spelled `material/slot.ext` (its
    target by that extension): files are named by program, not material (docs/pack.md, "One
    file per program"), so this asks the manifest."""
    import json
    pack = Path(pack)
    material, rest = use.split("/", 1)
    slot, ext = rest.split(".", 1)
    for v in json.loads((pack / "manifest.json").read_text())["variants"]:
        if (v["material"], v["slot"]) == (material, slot) and \
                targets()[v["target"]].file_ext == ext:
            return pack / v["file"]
    raise KeyError(f"{pack}: no use {use}")


def technique_target_cases(pairs) -> list:
    """pytest params of (technique, target) pairs, "<category>/<technique>-<target>", where the
    fast suite keeps one target per technique, rotating through the targets so every technique
    and every target stays in it; the other pairs are marked slow (.ci/run runs them). For the
    technique x target matrices that would otherwise dominate the README's test command."""
    from .catalog import techniques
    pairs, seen = list(pairs), {}
    for t, _ in pairs:
        seen.setdefault(t, len(seen))
    by_t: dict = {}
    for t, tg in pairs:              # rotate among the targets that emit it (the rest skip)
        if targets()[tg].emits(t):
            by_t.setdefault(t, []).append(tg)
    out = []
    for t, tg in pairs:
        emitting = by_t.get(t) or [tg]
        fast = emitting[seen[t] % len(emitting)]
        out.append(pytest.param(t, tg, id=f"{techniques()[t].category}/{t}-{tg}",
                                marks=() if tg == fast else pytest.mark.slow))
    return out
