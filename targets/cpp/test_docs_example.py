"""docs/cpp.md's buoyancy example, compiled and run exactly as written against the header
`shadergen build examples/water.sg` writes; its figures checked against the float64
reference. Skipped, with the reason, where no C++ compiler is installed."""
from __future__ import annotations

import json
import re
import subprocess

import numpy as np
from click.testing import CliRunner

from shadergen import api
from shadergen.cli import main
from shadergen.testing import EXAMPLES, ROOT, runner_for


def example_code() -> str:
    doc = (ROOT / "docs" / "cpp.md").read_text(encoding="utf-8")
    (code,) = re.findall(r"```cpp\n(.*?)```", doc, re.S)
    return code


def test_the_buoyancy_example_compiles_runs_and_finds_the_reference_surface(tmp_path):
    from shadergen.targets.cpp.compiler import compile_files
    runner = runner_for("cpp")
    r = CliRunner().invoke(main, ["build", str(EXAMPLES / "water.sg"), "--out",
                                  str(tmp_path / "out")])
    assert r.exit_code == 0, r.output
    pack = tmp_path / "out" / "water"
    (v,) = [v for v in json.loads((pack / "manifest.json").read_text())["variants"]
            if (v["material"], v["slot"], v["target"]) == ("ocean_waves", "geometry", "cpp")]
    header = (pack / v["file"]).read_text()
    exe = tmp_path / "buoyancy"
    ok, log = compile_files(runner.cmd, {"geometry.hpp": header, "example.cpp":
                                         example_code()},
                            ["-std=c++17", "-Wall", "-Wextra", "-Werror",
                             f"-DSG_WATER=sg::{v['entry'][3:]}", "example.cpp",
                             "-o", str(exe)])
    assert ok, log
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout
    rows = [list(map(float, m)) for m in re.findall(
        r"rest (\S+) (\S+) surface (\S+) (\S+) (\S+) height (\S+)", out)]
    assert len(rows) == 8
    rows = np.array(rows)
    # the batch's surface points are the float64 reference's at the same rest points
    params = {p.name: p.value for p in _ocean_waves().params.values()}
    grid = np.stack([rows[:, 0], rows[:, 1], np.full(8, 10.0), np.ones(8)], -1)[None]
    ref = api.run_reference("water_gerstner", {"grid": grid}, params, size=(8, 1))
    assert np.abs(rows[:, 2:5] - ref["position"][0, :, :3]).max() < 5e-5
    # the height: the example's three fixed-point steps towards P(r).xy = the hull point,
    # in float64
    for x, y, h in rows[:, [0, 1, 5]]:
        rest = np.array([x, y])
        for _ in range(4):
            p = api.run_reference("water_gerstner", {"grid": np.array(
                [[[rest[0], rest[1], 10.0, 1.0]]])}, params, size=(1, 1))["position"][0, 0]
            rest = rest + (np.array([x, y]) - p[:2])
        assert abs(p[2] - h) < 5e-5, (x, y, p, h)
    n = [float(v) for v in re.search(r"normal (\S+) (\S+) (\S+)", out).groups()]
    assert abs(np.linalg.norm(n) - 1.0) < 1e-5 and n[2] > 0.5
    assert float(re.search(r"buoyancy (\S+) N", out).group(1)) > 0.0


def _ocean_waves():
    from shadergen.dsl import check_file
    from shadergen.plan import make_plan
    plan = make_plan(check_file(EXAMPLES / "water.sg").scene(None))
    return next(v for v in plan.variants if v.material == "ocean_waves"
                and v.target.name == "cpp")
