"""semi_bilateral_upscale (TECHNIQUES.md s4, slide 41): validation of the example on both of
its targets, no bleeding across object ids, the bilinear fallback; and the benchmark figures
the semi-transparent docs quote (benchmarks/bench_reconstruction.py)."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen.target import targets
from shadergen.techniques.semi_bilateral_upscale.reference import bilinear_upscale
from shadergen.testing import assert_example_validates, rgba, ROOT, run_on

EXAMPLE_TARGETS = ("glsl", "opencl", "vulkan")      # examples/semi_transparent.sg's `targets`


@pytest.mark.parametrize("backend", EXAMPLE_TARGETS)
@pytest.mark.parametrize("technique", ["semi_bilateral_upscale"])
def test_validation_passes(technique, backend):
    assert_example_validates("semi_transparent.sg", technique, backend)


def _half(a):
    """As a half-float input stores it (api.prepare_inputs quantizes to the declared format)."""
    return np.asarray(a, np.float16).astype(np.float32)


def _id_edge_inputs(w, h, edge_x):
    """Two objects side by side at one depth with one normal: only the id tells them apart.
    The low-res buffers are rendered at their own texel centres (full-res x = 2i + 1)."""
    def level(n_w, n_h, x_centre):
        oid = (x_centre >= edge_x).astype(np.float32)
        oid = np.broadcast_to(oid, (n_h, n_w))
        geom = np.zeros((n_h, n_w, 4), np.float32)
        geom[..., 2], geom[..., 3] = 1.0, 5.0
        color = np.where(oid[..., None] > 0.5, [0.1, 0.2, 1.0], [1.0, 0.3, 0.1])
        return geom, rgba(np.repeat(oid[..., None], 3, -1)), _half(rgba(color))
    geom, oid, color = level(w, h, np.arange(w) + 0.5)
    geom_lo, oid_lo, color_lo = level(w // 2, h // 2, 2.0 * np.arange(w // 2) + 1.0)
    return {"geom": geom, "obj_id": oid, "color_lo": color_lo, "geom_lo": geom_lo,
            "obj_id_lo": oid_lo}, color


@pytest.mark.parametrize("backend", sorted(targets()))
@pytest.mark.parametrize("edge_x", [14, 13])
def test_bilateral_upscale_does_not_bleed_across_an_object_id_edge(backend, edge_x):
    w, h = 32, 8
    inputs, truth = _id_edge_inputs(w, h, edge_x)
    out = run_on("semi_bilateral_upscale", inputs, {}, backend)["color"]
    assert np.abs(out[..., :3] - truth[..., :3]).max() <= 1e-6
    # The test can fail: a plain bilinear upscale of the same buffer does bleed.
    plain = bilinear_upscale(inputs["color_lo"][..., :3], (w, h))
    assert np.abs(plain - truth[..., :3]).max() > 0.2


@pytest.mark.parametrize("backend", sorted(targets()))
def test_bilateral_falls_back_to_bilinear_where_no_tap_shares_the_id(backend):
    w, h = 16, 8
    inputs, _ = _id_edge_inputs(w, h, 100)          # one object everywhere ...
    inputs["obj_id"][3, 5, :3] = 7.0                  # ... but a 1-pixel one absent at 1/4 res
    inputs["color_lo"][..., 0] = _half(np.linspace(0.0, 1.0, w // 2))
    out = run_on("semi_bilateral_upscale", inputs, {}, backend)["color"]
    plain = bilinear_upscale(inputs["color_lo"][..., :3], (w, h))
    assert np.isfinite(out).all()
    assert abs(out[3, 5, 0] - plain[3, 5, 0]) <= 1e-6


DOC = ROOT / "docs" / "techniques.md"


def test_the_doc_quotes_the_benchmark_as_it_prints_today(capsys):
    """The figures in the doc are the benchmark's current output, not stale copies."""
    import importlib.util
    path = ROOT / "benchmarks" / "bench_reconstruction.py"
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
