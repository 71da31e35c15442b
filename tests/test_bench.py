"""`shadergen bench` (and its old name `tune`): pass-alone timing, error against the truth,
Pareto fronts, the bandwidth probe, folded vs uniform; `auto` knobs resolved from the float64
error and a cost table. Timings are never asserted (a shared machine): only that they exist
and what they are made of."""
from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from shadergen import costs
from shadergen.bench import bench, front, technique_case
from shadergen.bench import plot as plotting
from shadergen.bench.measure import pass_bytes
from shadergen.catalog import techniques
from shadergen.cli import main
from shadergen.dsl import check_source
from shadergen.errors import ShadergenError
from shadergen.plan import make_plan
from shadergen.quality import setting_errors
from shadergen.runners import BackendUnavailable, runnable_targets
from shadergen.testing import every_target, runner_for

TECH = "jitter_disk_blur"


def _target() -> str:
    have = runnable_targets()
    timed = [n for n in ("glsl", "opencl", "glsl_es") if n in have]
    if not timed:
        pytest.skip("no target with a pass timer can start here")
    return timed[0]                       # the fastest compiler first


def test_front_keeps_exactly_the_points_nothing_beats():
    pts = [(1.0, 0.5), (2.0, 0.1), (1.5, 0.6), (3.0, 0.1), (0.5, 0.9), (2.0, 0.1)]
    # (1.5, 0.6) is beaten by (1.0, 0.5); (3.0, 0.1) by (2.0, 0.1); equal points both stay
    assert front(pts) == [True, True, False, False, True, True]


@pytest.mark.parametrize("target", every_target())
def test_the_copy_probe_moves_the_data_and_the_timer_times_it(target):
    r = runner_for(target)
    try:
        req = r.copy_request((16, 8))
    except BackendUnavailable as e:            # cpp: no pass timer (docs/bench.md)
        pytest.skip(str(e))
    assert np.array_equal(r.run(req)["o"], req.textures["t"])     # really texel in, texel out
    assert pass_bytes(req) == 2 * 16 * 8 * 16
    t = r.time_pass(req, repeat=3, warmup=1)
    assert len(t.samples) == 3 and all(s > 0 for s in t.samples)
    # a CPU driver is timed against an empty pass, a GPU by its own clock
    assert (t.method, len(t.empty)) in (("wall-minus-empty", 3), ("timer-query", 0),
                                        ("profiling-events", 0), ("timestamps", 0))


def test_a_sweep_measures_every_setting_against_the_truth():
    name = _target()
    r = bench([technique_case(TECH)], size=(32, 32), target_names=[name, "cpp"], knob="taps",
              repeat=1)
    (c,) = r.cases
    assert set(c.folded) == {name} and set(c.uniform) == {name} and c.uniforms == ["radius"]
    (s,) = c.sweeps
    q = techniques()[TECH].quality["taps"]
    assert [p.value for p in s.points] == sorted(set(q.values) | {q.truth})
    by = {p.value: p for p in s.points}
    assert by[q.truth].algorithmic["max_abs"] == 0.0
    assert by[min(q.values)].algorithmic["max_abs"] > 2 * by[max(q.values)].algorithmic["max_abs"]
    tol = techniques()[TECH].tolerance.max_abs
    for p in s.points:
        # the backend gives up what the algorithm gives up, plus its arithmetic
        assert abs(p.error[name]["max_abs"] - p.algorithmic["max_abs"]) <= tol
    assert by[q.truth].on_front[name]          # the most accurate point is never beaten
    assert s.default == techniques()[TECH].params["taps"].default
    from shadergen.bench.measure import TEXEL_BYTES
    stored = sum(TEXEL_BYTES[i.format] for i in techniques()[TECH].inputs.values())
    assert r.bandwidth[name] > 0 and c.bytes == 32 * 32 * (stored + 16)
    assert "cpp" in r.skipped and "cpp" not in r.devices   # no pass timer: said, not timed


def test_the_precision_modes_are_a_knob_of_every_technique():
    name = _target()
    r = bench([technique_case("pyramid_downsample")], size=(16, 16), target_names=[name],
              knob="precision", repeat=1)
    (s,) = r.cases[0].sweeps
    by = {p.value: p for p in s.points}
    assert list(by) == ["high", "medium", "fast"] and s.default == "high"
    tol = techniques()["pyramid_downsample"].tolerance.max_abs
    assert by["high"].algorithmic["max_abs"] == 0 and by["high"].error[name]["max_abs"] <= tol
    # float16 storage gives up about 2^-11 of the values, on the backend as in float64
    assert 0 < by["medium"].algorithmic["max_abs"] <= 2 * by["medium"].error[name]["max_abs"]
    assert s.why_default                         # the default's place on the front explained


def test_cli_table_json_and_the_tune_alias():
    name = _target()
    args = ["--technique", TECH, "--size", "16x16", "--repeat", "1", "--target", name,
            "--knob", "taps"]
    out = CliRunner().invoke(main, ["bench", *args])
    assert out.exit_code == 0, out.output
    assert f"{name} ms" in out.output and "uniform/folded" in out.output
    data = json.loads(CliRunner().invoke(main, ["bench", *args, "--json"]).output)
    sweep = data["cases"][0]["sweeps"][0]
    assert sweep["knob"] == "taps" and data["cases"][0]["folded"][name]["bound_ms"] > 0
    alias = CliRunner().invoke(main, ["tune", TECH, *args[2:], "--json"])
    assert CliRunner().invoke(main, ["tune", "skin_oily_blinn_phong"]).exit_code == 2
    assert json.loads(alias.output)["cases"][0]["technique"] == TECH


def test_markdown_replaces_only_its_device_classs_section(tmp_path):
    from shadergen.bench.command import write_markdown
    r = bench([technique_case("pyramid_downsample")], size=(8, 8), target_names=[_target()],
              knob="tent", repeat=1)
    doc = tmp_path / "d.md"
    doc.write_text("head\n<!-- bench:cpu -->\nSTALE\n<!-- /bench:cpu -->\n"
                   "<!-- bench:gpu -->\nkept\n<!-- /bench:gpu -->\ntail\n")
    write_markdown(r, doc, [], None, "shadergen bench ...")
    text = doc.read_text()
    assert "STALE" not in text and "kept" in text and text.startswith("head\n")
    assert "### pyramid_downsample" in text and text.endswith("tail\n")
    (tmp_path / "none.md").write_text("no markers\n")
    with pytest.raises(ShadergenError, match="markers"):
        write_markdown(r, tmp_path / "none.md", [], None, "x")


def test_plot_without_matplotlib_says_how_to_get_it(monkeypatch, tmp_path):
    monkeypatch.setattr(plotting, "available", lambda: False)
    out = CliRunner().invoke(main, ["bench", "--technique", TECH, "--plot", str(tmp_path)])
    assert out.exit_code == 2 and "shadergen[plot]" in out.output


def test_plot_writes_one_png_per_knob(tmp_path):
    pytest.importorskip("matplotlib")
    name = _target()
    out = CliRunner().invoke(main, ["bench", "--technique", "pyramid_downsample", "--size",
                                    "16x16", "--repeat", "1", "--target", name, "--plot",
                                    str(tmp_path), "--knob", "tent"])
    assert out.exit_code == 0, out.output
    (png,) = tmp_path.iterdir()
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bad_requests_are_diagnostics_with_exit_2():
    for args, words in ((["--technique", "nope"], "unknown technique"),
                        (["--technique", TECH, "--knob", "radius"], "no quality knob 'radius'"),
                        (["--material", "face"], "--material selects uses of a SCENE"),
                        (["--technique", TECH, "--size", "0x3"], "WIDTHxHEIGHT")):
        r = CliRunner().invoke(main, ["bench", *args])
        assert r.exit_code == 2 and words in r.output, (args, r.output)


# -- auto ------------------------------------------------------------------------------------

def _scene(arg: str, extra: str = "", targets_="glsl, opencl") -> str:
    return (f"material m : opaque {{\n  blur = {TECH}(taps: {arg})\n}}\n"
            f"scene s {{ use m  targets {targets_}  resolution = (32, 32){extra} }}\n")


@pytest.fixture
def synthetic_costs(tmp_path, monkeypatch):
    """A cost table whose times grow with the tap count (glsl) -- what any device shows, here
    without the noise of a measurement."""
    monkeypatch.setattr(costs, "folder", lambda: tmp_path)
    q = techniques()[TECH].quality["taps"]
    table = {"device_class": "cpu", "devices": {}, "costs": {TECH: {"taps": {
        costs.key(v): {"glsl": 0.1 * v} for v in set(q.values) | {q.truth}}}}}
    (tmp_path / "cpu.json").write_text(json.dumps(table))
    return tmp_path / "cpu.json"


def _plan(text: str):
    return make_plan(check_source(text, "t.sg").scene(None))


def test_auto_picks_the_cheapest_setting_within_the_budget_and_follows_the_budget(
        synthetic_costs):
    errors = dict(setting_errors(TECH, "taps", json.dumps(
        {n: p.default for n, p in techniques()[TECH].params.items()} | {"taps": 32},
        sort_keys=True), (32, 32)))
    ordered = sorted(errors.items(), key=lambda kv: kv[1], reverse=True)
    # two budgets between the errors of distinct settings: each admits a different cheapest
    loose = (ordered[0][1] + ordered[1][1]) / 2
    tight = (ordered[-2][1] + ordered[-1][1]) / 2
    got = {}
    for budget in (loose, tight):
        (c,) = _plan(_scene(f"auto({budget})")).choices
        cheapest = min((v for v, e in errors.items() if e <= budget), key=lambda v: 0.1 * v)
        assert c.value == cheapest and c.error <= budget and "cheapest" in c.why
        got[budget] = c.value
    assert got[loose] != got[tight]
    # plain `auto` takes the scene's error_budget
    (c,) = _plan(_scene("auto", "  error_budget = %r" % loose)).choices
    assert c.value == got[loose] and c.budget == loose


def test_the_chosen_settings_measured_error_is_within_the_budget():
    """On the committed cost table and a real backend: the pack's output at the chosen
    setting is within budget + the technique's tolerance of the truth reference."""
    from shadergen.inputs import make_inputs
    from shadergen.metrics import compare
    from shadergen.reference import REFERENCES
    from shadergen.render import render_variant
    from shadergen.validate import request_for
    name = _target()
    t = techniques()[TECH]
    inputs = make_inputs(t.inputs, (32, 32), 0)
    truth = REFERENCES[TECH](inputs, {n: p.default for n, p in t.params.items()} |
                             {"taps": t.quality["taps"].truth})["blurred"]
    for budget in (0.25, 0.12, 0.05):
        plan = _plan(_scene(f"auto({budget})", targets_=name))
        (c,) = plan.choices
        (v,) = plan.variants
        assert v.params["taps"].value == c.value
        out = runner_for(name).run(request_for(v, render_variant(v), inputs, (32, 32)))
        measured = compare(out["blurred"], truth, 1.0).max_abs
        assert measured <= budget + t.tolerance.max_abs, (budget, c.value, measured)


def test_the_committed_cost_table_covers_every_declared_knob():
    table = costs.load(costs.DEFAULT_CLASS)["costs"]
    for t in techniques().values():
        for k, q in t.quality.items():
            if q.content:            # not `auto`-able: the table is for auto knobs
                continue
            have = table.get(t.name, {}).get(k, {})
            missing = [v for v in set(q.values) | {q.truth} if costs.key(v) not in have]
            assert not missing, f"{t.name}.{k}: no cost for {missing}: run docs/bench.md's command"


def test_check_plan_says_what_was_chosen_and_the_depfile_lists_the_table(
        synthetic_costs, tmp_path):
    sg = tmp_path / "a.sg"
    sg.write_text(_scene("auto(0.2)"))
    out = CliRunner().invoke(main, ["check", str(sg), "--plan"])
    assert out.exit_code == 0, out.output
    (choice,) = json.loads(out.output)[0]["auto"]
    assert choice["knob"] == "taps" and "within the budget 0.2" in choice["why"]
    assert len(choice["candidates"]) == len(set(techniques()[TECH].quality["taps"].values) | {32})
    dep = tmp_path / "a.d"
    out = CliRunner().invoke(main, ["build", str(sg), "--out", str(tmp_path / "out"),
                                    "--depfile", str(dep), "-q"])
    assert out.exit_code == 0, out.output
    assert str(synthetic_costs) in dep.read_text()
    # the pack is the one writing the chosen value gives
    fixed = tmp_path / "b.sg"
    fixed.write_text(_scene(str(choice["value"])))
    out = CliRunner().invoke(main, ["build", str(fixed), "--out", str(tmp_path / "fixed"), "-q"])
    assert out.exit_code == 0, out.output
    def sources(pack):      # by program: the same names and bytes when the choice is the same
        return {f.relative_to(pack).as_posix(): f.read_bytes() for f in pack.rglob("*")
                if f.is_file() and f.name != "manifest.json"}
    assert sources(tmp_path / "out/s") == sources(tmp_path / "fixed/s")


@pytest.mark.parametrize("arg, words, at", [
    ("auto(0.1)", None, None),
    ("auto", "needs an error budget", "auto"),
    ("auto(2)", "out of range", "2)"),
    ("auto(auto)", "`auto` may only be the whole value", "auto)"),
])
def test_auto_errors_are_located(synthetic_costs, arg, words, at):
    text = _scene(arg)
    if words is None:
        _plan(text)
        return
    with pytest.raises(ShadergenError) as e:
        _plan(text)
    d = e.value.diagnostics[0]
    line = text.splitlines()[1]
    assert words in d.message and d.code in ("E-auto", "E-range") and d.span.line == 2, str(e.value)
    assert d.span.col == line.index(at, line.index("taps")) + 1, str(e.value)


def test_auto_on_a_parameter_that_is_no_quality_knob_is_located():
    text = f"material m : opaque {{\n  blur = {TECH}(radius: auto(0.1))\n}}\nscene s {{ use m }}\n"
    with pytest.raises(ShadergenError) as e:
        check_source(text, "t.sg")
    d = e.value.diagnostics[0]
    assert d.code == "E-auto" and "not a quality knob" in d.message and d.span.line == 2


def test_a_content_knob_is_measured_against_its_own_setting():
    """water_gerstner's waves (against = "setting"): fewer waves are another sea, so each
    backend error is against the reference at that wave count (small: float32 arithmetic),
    while the float64 column says how far that sea is from the truth's (metres); the front
    does not rank it, and `auto` refuses it."""
    name = _target()
    r = bench([technique_case("water_gerstner")], size=(32, 16), target_names=[name],
              knob="waves", repeat=1)
    (s,) = r.cases[0].sweeps
    assert s.content and [p.value for p in s.points] == [1, 2, 4, 8, 16]
    tol = techniques()["water_gerstner"].tolerance.max_abs
    for p in s.points:
        assert p.error[name]["max_abs"] <= tol, p.value
    assert all(p.algorithmic["max_abs"] > 0.1 for p in s.points if p.value != 16)
    assert s.default_on_front(name) is None
    from shadergen.bench.tables import text
    assert "content" in text(r) and "NO REASON" not in text(r)
    from shadergen.dsl import check_source
    with pytest.raises(ShadergenError, match="content"):
        check_source("material m : water {\n  geometry = water_gerstner(waves: auto(0.1))\n}\n"
                     "scene s { use m  targets glsl }\n", "auto.sg")


def test_a_geometry_pass_is_said_not_timed_rather_than_timed_as_a_screen_pass():
    name = _target()
    r = bench([technique_case("water_gerstner_mesh")], size=(16, 16), target_names=[name],
              repeat=1)
    (why,) = r.not_timed.values()
    assert r.cases == [] and list(r.not_timed) == ["bench.geometry (water_gerstner_mesh)"]
    assert "geometry pass" in why
    assert r.to_json()["not_timed"] == r.not_timed
