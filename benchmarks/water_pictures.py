"""The water pictures of docs/techniques.md (ocean, swamp and river water, decals and the light
from below): float64 references of examples/water.sg's materials on the default validation inputs,
with the OpenCL error heatmap where one is shown, panels side by side, the report's display
mapping: python benchmarks/water_pictures.py [--size 256x192] -> docs/img/water_*.png"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from doc_pictures import _panel, _save  # noqa: E402  (the same panels and display mapping)

from shadergen import api  # noqa: E402
from shadergen.catalog import techniques  # noqa: E402
from shadergen.dsl import check_file  # noqa: E402
from shadergen.plan import make_plan  # noqa: E402
from shadergen.report import heatmap  # noqa: E402
from shadergen.testing import EXAMPLES  # noqa: E402


def _uses() -> dict[tuple[str, str], dict]:
    plan = make_plan(check_file(EXAMPLES / "water.sg").scene(None))
    return {(v.material, v.slot): {n: p.value for n, p in v.params.items()}
            for v in plan.variants}


def _heat(technique, inputs, params, size, output="color"):
    out = api.run_technique(technique, inputs, params, "opencl", size=size)[output]
    ref = api.run_reference(technique, inputs, params, size=size)[output]
    return heatmap(out, ref, techniques()[technique].tolerance.max_abs, 3)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--size", default="256x192")
    size = tuple(int(v) for v in ap.parse_args(argv).size.split("x"))
    uses = _uses()
    # the light from below: back buffer, murky_harbour, OpenCL error
    p = uses[("murky_harbour", "refraction")]
    inp = api.default_inputs("water_underwater", size)
    ref = api.run_reference("water_underwater", inp, p, size=size)["color"]
    _save("water_underwater", [_panel(inp["backbuffer"]), _panel(ref, inp["backbuffer"]),
                               _heat("water_underwater", inp, p, size)])
    # ocean water: the surface pass of tropical_sea
    p = uses[("tropical_sea", "surface")]
    inp = api.default_inputs("water_surface", size)
    ref = api.run_reference("water_surface", inp, p, size=size)["color"]
    _save("water_surface", [_panel(inp["backbuffer"]), _panel(ref),
                            _heat("water_surface", inp, p, size)])
    # swamp water with its own normals: BB, swamp_pond, OpenCL error
    p = uses[("swamp_pond", "surface")]
    inp = api.default_inputs("water_swamp", size)
    ref = api.run_reference("water_swamp", inp, p, size=size)["color"]
    bb = np.repeat(np.repeat(inp["swamp_blur"], 32, 0), 32, 1)[:size[1], :size[0]]
    _save("water_swamp", [_panel(bb), _panel(ref), _heat("water_swamp", inp, p, size)])
    # river water: the flow (velocity as colour, foam amount in blue), its normal, the river
    # material's surface pass reading both
    pf, ps = uses[("river", "flow")], uses[("river", "surface")]
    inp = api.default_inputs("water_river", size)
    flow = api.run_reference("water_river", inp, pf, size=size)
    f = inp["river_flow"].astype(np.float64)
    shown = np.stack([0.5 + 0.2 * f[..., 0], 0.5 + 0.2 * f[..., 1], f[..., 2]], -1)
    surf = api.default_inputs("water_surface", size)
    surf |= {"normal": flow["normal"], "foam_map": flow["foam"]}
    col = api.run_reference("water_surface", surf, ps, size=size)["color"]
    _save("water_river", [_panel(shown), _panel(0.5 + 0.5 * flow["normal"][..., :3] * [4, 1, 4]
                                                - [0, 0.5, 0]), _panel(col)])
    # decals: the water pass's colour, the decal texture, sea_decals
    p = uses[("sea_decals", "decals")]
    inp = api.default_inputs("water_decals", size)
    ref = api.run_reference("water_decals", inp, p, size=size)["color"]
    decal = inp["decal"].astype(np.float64)
    shown = decal[..., :3] * decal[..., 3:] + 0.5 * (1 - decal[..., 3:])
    _save("water_decals", [_panel(inp["water"]), _panel(shown), _panel(ref, inp["water"])])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
