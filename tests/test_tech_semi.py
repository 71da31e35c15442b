"""Semi-transparent techniques (TECHNIQUES.md s4, slides 32-46): validation on both backends
and behaviour that follows from the slides (pattern ratios, exact reconstruction of constant
and linear fields, no bleeding across object ids, no branching)."""
from __future__ import annotations

import functools

import numpy as np
import pytest

from shadergen import api
from shadergen.catalog import techniques
from shadergen.reference.semi_transparent import bilinear_upscale

from shadergen.testing import EXAMPLES, require_runner

BACKENDS = ("glsl", "opencl")
SEMI = ("semi_checker_gbuffer", "semi_checker_resolve", "semi_layers_gbuffer",
        "semi_layers_resolve", "semi_bilateral_upscale")
# The talk's quality ratios per 2x2 quad (slide 34), in quarters, layer 0 = the solid.
RATIOS = {0: (3, 1), 1: (2, 2), 2: (2, 1, 1), 3: (1, 1, 1, 1)}


@functools.cache
def _report(backend: str):
    return api.validate_file(EXAMPLES / "semi_transparent.sg", backends=[backend])


def _run(technique, inputs, params, backend):
    """Run with `inputs` in declaration order (it is the kernel's argument order)."""
    require_runner(backend)
    ordered = {n: inputs[n] for n in techniques()[technique].inputs}
    return api.run_technique(technique, ordered, params, backend=backend)


def _rgba(rgb, a=1.0):
    rgb = np.asarray(rgb, np.float32)
    return np.concatenate([rgb, np.full(rgb.shape[:2] + (1,), a, np.float32)], -1)


def test_the_example_uses_every_semi_technique():
    used = {c.technique for c in _report("glsl").cases}
    assert set(SEMI) <= used
    assert {t for t in techniques() if t.startswith("semi_")} == set(SEMI)


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("technique", SEMI)
def test_validation_passes(technique, backend):
    require_runner(backend)
    cases = [c for c in _report(backend).cases if c.technique == technique]
    assert cases, f"examples/semi_transparent.sg does not use {technique}"
    for c in cases:
        (b,) = c.backends
        assert b.status == "ok", (c.material, b.status, b.reason,
                                  {k: m.max_abs for k, m in b.metrics.items()})


@pytest.mark.parametrize("backend", BACKENDS)
def test_every_pattern_validates_including_odd_sizes(backend):
    """Patterns the example does not use, and odd sizes (mirrored borders), still match."""
    for technique, params, size in (("semi_layers_resolve", {"pattern": 1}, (33, 17)),
                                    ("semi_layers_resolve", {"pattern": 3}, (17, 33)),
                                    ("semi_layers_gbuffer", {"pattern": 0, "layer": 1}, (16, 16)),
                                    ("semi_checker_resolve", {"phase": 0}, (31, 9))):
        inputs = api.default_inputs(technique, size)
        out = _run(technique, inputs, params, backend)
        ref = api.run_reference(technique, inputs, params)
        tol = techniques()[technique].tolerance.max_abs
        for name in ref:
            err = np.abs(out[name].astype(np.float64) - ref[name]).max()
            assert err <= tol, (technique, params, name, err)


def _full_coverage(w, h):
    n = np.zeros((h, w, 4), np.float32)
    n[..., 2] = 1.0
    n[..., 3] = 1.0          # covered everywhere
    return {"surface_normal": n, "surface_specular": np.full((h, w, 4), 0.5, np.float32)}


@pytest.mark.parametrize("backend", BACKENDS)
def test_pattern_ratios_are_exact_in_every_quad(backend):
    w, h = 12, 8
    inputs = _full_coverage(w, h)
    for pattern, ratio in RATIOS.items():
        written = np.zeros((h, w), int)
        counts = []
        for layer in (1, 2, 3):
            out = _run("semi_layers_gbuffer", inputs, {"pattern": pattern, "layer": layer}, backend)
            mine = out["albedo"][..., 0] == 1.0        # killed pixels keep the cleared 0
            written += mine
            counts.append(mine.reshape(h // 2, 2, w // 2, 2).sum(axis=(1, 3)))
        assert written.max() <= 1, f"pattern {pattern}: two layers share a pixel"
        solid = 4 - sum(counts)
        got = [solid] + counts
        want = list(ratio) + [0] * (4 - len(ratio))
        for k in range(4):
            assert (got[k] == want[k]).all(), (pattern, k, got[k])


@pytest.mark.parametrize("backend", BACKENDS)
def test_checkerboard_write_is_the_phase_and_coverage_only(backend):
    w, h = 10, 6
    inputs = _full_coverage(w, h)
    inputs["surface_normal"][:, :3, 3] = 0.0         # not covered in the first 3 columns
    for phase in (0, 1):
        out = _run("semi_checker_gbuffer", inputs, {"phase": phase}, backend)
        yy, xx = np.mgrid[0:h, 0:w]
        want = (((xx + yy) & 1) == phase) & (xx >= 3)
        assert ((out["albedo"][..., 0] == 1.0) == want).all()
        assert np.allclose(out["albedo"][want, :3], 1.0)       # albedo 1 on the surface


def _half(a):
    """As a half-float input stores it (api.prepare_inputs quantizes to the declared format)."""
    return np.asarray(a, np.float16).astype(np.float32)


CONSTANT = np.float16([0.3, 0.7, 1.25]).astype(np.float32)   # exact in the half-float buffer


@pytest.mark.parametrize("backend", BACKENDS)
def test_checker_reconstruction_is_exact_on_constant_and_linear_fields(backend):
    w, h = 16, 12
    surface = _rgba(np.full((h, w, 3), 0.5), 0.5)
    const = _rgba(np.broadcast_to(CONSTANT, (h, w, 3)))
    out = _run("semi_checker_resolve", {"accum": const, "surface": surface}, {}, backend)
    assert (out["light"][..., :3] == CONSTANT).all()
    assert (out["background"][..., :3] == CONSTANT).all()
    # A field linear in x and y: the cross mean equals the centre away from the border.
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    ramp = _rgba(np.stack([xx / 16, yy / 16, (xx + yy) / 32], -1))
    out = _run("semi_checker_resolve", {"accum": ramp, "surface": surface}, {}, backend)
    inner = (slice(1, -1), slice(1, -1), slice(0, 3))
    assert np.abs(out["light"][inner] - ramp[inner]).max() <= 1e-6
    assert np.abs(out["background"][inner] - ramp[inner]).max() <= 1e-6


@pytest.mark.parametrize("backend", BACKENDS)
def test_layer_reconstruction_is_exact_on_a_constant_field(backend):
    w, h = 12, 10
    const = _rgba(np.broadcast_to(CONSTANT, (h, w, 3)))
    mats = {f"layer{k}": _rgba(np.full((h, w, 3), 1.0), 0.4) for k in (1, 2, 3)}
    inputs = {"accum": const, "solid": _rgba(np.ones((h, w, 3))), **mats}
    for pattern, ratio in RATIOS.items():
        out = _run("semi_layers_resolve", inputs, {"pattern": pattern}, backend)
        for k in range(len(ratio)):
            # A weighted mean of equal samples: only the division rounds (<= 3 ULP).
            err = np.abs(out[f"light{k}"][..., :3] - CONSTANT) / CONSTANT
            assert err.max() <= 4e-7, (pattern, k, err.max())
        # ... and albedo 1 layers blended over it give the constant back.
        assert np.abs(out["color"][..., :3] - CONSTANT).max() <= 1e-6


def _id_edge_inputs(w, h, edge_x):
    """Two objects side by side at one depth with one normal: only the id tells them apart.
    The low-res buffers are rendered at their own texel centres (full-res x = 2i + 1)."""
    def level(n_w, n_h, x_centre):
        oid = (x_centre >= edge_x).astype(np.float32)
        oid = np.broadcast_to(oid, (n_h, n_w))
        geom = np.zeros((n_h, n_w, 4), np.float32)
        geom[..., 2], geom[..., 3] = 1.0, 5.0
        color = np.where(oid[..., None] > 0.5, [0.1, 0.2, 1.0], [1.0, 0.3, 0.1])
        return geom, _rgba(np.repeat(oid[..., None], 3, -1)), _half(_rgba(color))
    geom, oid, color = level(w, h, np.arange(w) + 0.5)
    geom_lo, oid_lo, color_lo = level(w // 2, h // 2, 2.0 * np.arange(w // 2) + 1.0)
    return {"geom": geom, "obj_id": oid, "color_lo": color_lo, "geom_lo": geom_lo,
            "obj_id_lo": oid_lo}, color


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("edge_x", [14, 13])
def test_bilateral_upscale_does_not_bleed_across_an_object_id_edge(backend, edge_x):
    w, h = 32, 8
    inputs, truth = _id_edge_inputs(w, h, edge_x)
    out = _run("semi_bilateral_upscale", inputs, {}, backend)["color"]
    assert np.abs(out[..., :3] - truth[..., :3]).max() <= 1e-6
    # The test can fail: a plain bilinear upscale of the same buffer does bleed.
    plain = bilinear_upscale(inputs["color_lo"][..., :3], (w, h))
    assert np.abs(plain - truth[..., :3]).max() > 0.2


@pytest.mark.parametrize("backend", BACKENDS)
def test_bilateral_falls_back_to_bilinear_where_no_tap_shares_the_id(backend):
    w, h = 16, 8
    inputs, _ = _id_edge_inputs(w, h, 100)          # one object everywhere ...
    inputs["obj_id"][3, 5, :3] = 7.0                  # ... but a 1-pixel one absent at 1/4 res
    inputs["color_lo"][..., 0] = _half(np.linspace(0.0, 1.0, w // 2))
    out = _run("semi_bilateral_upscale", inputs, {}, backend)["color"]
    plain = bilinear_upscale(inputs["color_lo"][..., :3], (w, h))
    assert np.isfinite(out).all()
    assert abs(out[3, 5, 0] - plain[3, 5, 0]) <= 1e-6


@pytest.mark.parametrize("technique", ["semi_checker_resolve", "semi_layers_resolve"])
def test_reconstruction_has_no_branches(technique):
    """Slide 41: 'no branching needed' -- the generated kernel body has no if / ?: at all."""
    from shadergen.render import render_variant
    for params in ([{"pattern": p} for p in RATIOS] if "layers" in technique else [{}]):
        src = render_variant(api._variant(technique, "opencl", params))
        body = src[src.index("__kernel"):]
        code = "\n".join(line.split("//")[0] for line in body.splitlines())
        assert "if (" not in code.replace("if (sg_pixel.x >= sg_size.x", "") and "?" not in code


DOC = EXAMPLES.parent / "docs" / "techniques.md"


def test_the_doc_quotes_the_benchmark_as_it_prints_today(capsys):
    """The figures in the doc are the benchmark's current output, not stale copies."""
    import importlib.util
    path = EXAMPLES.parent / "benchmarks" / "bench_reconstruction.py"
    spec = importlib.util.spec_from_file_location("bench_reconstruction", path)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    assert bench.main(["--size", "256"]) == 0
    printed = capsys.readouterr().out
    text = DOC.read_text(encoding="utf-8")
    blocks = [b.strip("\n") for b in printed.split("\n\n")[1:] if b.strip()]
    assert len(blocks) == 4
    for block in blocks:
        assert block in text, block.splitlines()[0]
