"""The stress engine (shadergen/stress, `shadergen stress`): each technique category has a
deliberately unguarded template that the stress must catch, while the shipped template passes
the same cases; the guards' threshold is one value on every side; the CLI's exit codes."""
from __future__ import annotations

import json
import re

import pytest
from click.testing import CliRunner

from shadergen.catalog import techniques
from shadergen.cli import main
from shadergen.resources import targets_root
from shadergen.stress import _variants, stress_technique
from shadergen.testing import require_runner
from shadergen.target import targets

# The dialect's unguarded normalize, as each target spells a dialect call to it.
_UNGUARDED = {"glsl": "normalize(", "glsl_es": "normalize(", "opencl": "sg_normalize(",
              "cpp": "normalize("}
_USE = re.compile(r"(?<!#define )\bsafe_normalize\(")


def _unguard_normalize(source: str) -> str:
    """Every use (not the prelude's definition) of safe_normalize as plain normalize."""
    spelled = _UNGUARDED["opencl" if "__kernel" in source else "glsl"]
    return _USE.sub(spelled, source)


class _Replace:
    """A planted edit: regex `old` -> `new` in every generated source (after the target's
    renames and literal suffixes); `hits` counts the sources it changed."""

    def __init__(self, old: str, new: str):
        self.old, self.new, self.hits = re.compile(old), new, 0

    def __call__(self, source: str) -> str:
        out, n = self.old.subn(self.new, source)
        self.hits += bool(n)
        return out


# category -> (technique, parameters over its defaults, the unguarded edit, what it removes)
PLANTED = {
    "skin": ("skin_oily_blinn_phong", {}, _unguard_normalize, "safe_normalize"),
    "hair": ("hair_ward", {}, _unguard_normalize, "safe_normalize"),
    "glass": ("refraction_masked", {}, _unguard_normalize, "safe_normalize"),
    "water": ("water_underwater", {}, _unguard_normalize, "safe_normalize"),
    "semi_transparent": ("semi_checker_gbuffer", {}, _unguard_normalize, "safe_normalize"),
    "shadow": ("shadow_dp_pcf", {}, _unguard_normalize, "safe_normalize"),
    # the noise rotation used without normalising: a non-unit rotation scales the disc
    "jitter": ("jitter_disk_blur", {"noise_rotation": True},
               _Replace(r"safe_normalize\((fetch\(noise, p\)\.xy \* 2\.0f? - 1\.0f?)\)", r"(\1)"),
               "normalisation"),
    # the edge weight without its clamp: mix extrapolates past the tent
    "transparency_simple": ("edge_aa", {},
                            _Replace(r"saturate\((f?abs\(ndn)", r"(\1"),
                            "saturate"),
    # a pyramid level's weight without its clamp: negative weights far from the level
    "translucency": ("translucency_lerp", {},
                     _Replace(r"saturate\((1\.0f? - f?abs\(level - 3\.0f?\))\)", r"(\1)"),
                     "saturate"),
}


def test_every_category_has_a_planted_case():
    assert {t.category for t in techniques().values()} == set(PLANTED)


def _stress(technique: str, extra: dict, edit=None):
    base = {n: p.default for n, p in techniques()[technique].params.items()} | extra
    for name in sorted(targets()):
        if targets()[name].emits(technique):
            require_runner(targets()[name].runner)
    return stress_technique(techniques()[technique], _variants(technique, sorted(targets()),
                                                              base), base, count=1, edit=edit)


@pytest.mark.parametrize("category", sorted(PLANTED))
def test_unguarded_template_is_caught(category):
    technique, extra, edit, what = PLANTED[category]
    shipped = _stress(technique, extra)
    assert shipped.ok, [(f.set_label, f.check, f.why, f.case) for f in shipped.failures[:5]]
    planted = _stress(technique, extra, edit)
    assert getattr(edit, "hits", 1), f"the planted edit matched no {technique} source"
    assert not planted.ok, f"{technique} without its {what} passed the stress"
    # caught at a value a backend got wrong against the reference, not only as two backends
    # apart (where a driver absorbs the NaN, e.g. Mesa's max(NaN, 0) = 0, that one passes)
    caught = {f.check for f in planted.failures}
    assert caught & set(shipped.worst), caught
    assert "reference" not in caught


def test_normalisation_threshold_is_one_value_everywhere():
    from shadergen.reference import NORM2_MIN
    guards = (targets_root() / "_shared" / "guards.j2").read_text()
    assert float(re.search(r"#define SG_NORM2_MIN (\S+)", guards).group(1)) == NORM2_MIN
    cpp = (targets_root() / "cpp" / "prelude.j2").read_text()
    assert float(re.search(r"return d > (\S+?)f \?", cpp).group(1)) == NORM2_MIN


def test_map_roughness_is_held_to_the_declared_range():
    from shadergen.reference.skin_common import ROUGHNESS_RANGE
    for t in ("skin_cook_torrance", "skin_ksk_specular"):
        assert tuple(techniques()[t].params["roughness"].range) == ROUGHNESS_RANGE


# Regression cases of the fixes (each a planted case of the technique's [stress] domain):
# a light or a position at the shaded point, zero/denormal normals, an 8-bit roughness of
# 0, a select next to an HDR neighbour.
@pytest.mark.parametrize("technique", ["hair_ward", "skin_oily_blinn_phong",
                                       "skin_cook_torrance", "skin_ksk_specular",
                                       "shadow_dp_pcf", "skin_translucency_shadow",
                                       "semi_checker_resolve", "semi_layers_resolve",
                                       "reflection_spheremap", "glass_fresnel"])
def test_fixed_degenerate_inputs_pass(technique):
    r = _stress(technique, {})
    assert r.ok, [(f.set_label, f.check, f.why, f.case) for f in r.failures[:5]]
    assert r.cases > 0 and all(n == 0 for n in r.nonfinite.values())


def test_cli_stress_technique_json_and_exit_codes():
    require_runner(targets()["glsl"].runner)
    res = CliRunner().invoke(main, ["stress", "--technique", "hair_ward", "--cases", "1",
                                    "--target", "glsl", "--json"])
    assert res.exit_code == 0, res.output
    d = json.loads(res.output)
    assert d["ok"] and d["failures"] == 0 and d["cases"] > 0
    assert d["nonfinite"] == {"glsl": 0}
    bad = CliRunner().invoke(main, ["stress", "--technique", "no_such"])
    assert bad.exit_code == 2 and "unknown technique" in bad.output
    none = CliRunner().invoke(main, ["stress"])
    assert none.exit_code == 2


def test_cli_stress_failure_prints_the_case_and_exits_1(monkeypatch):
    """A failing case is printed with its parameters, texels and a reproducing command."""
    require_runner(targets()["glsl"].runner)
    import shadergen.stress as st
    real = st.stress_technique

    def unguarded(*a, **k):
        return real(*a, **k, edit=_unguard_normalize)
    monkeypatch.setattr(st, "stress_technique", unguarded)
    res = CliRunner().invoke(main, ["stress", "--technique", "hair_ward", "--cases", "0",
                                    "--target", "glsl", "--seed", "3"])
    assert res.exit_code == 1, res.output
    assert "FAILED: hair_ward" in res.output and "normal = (" in res.output
    assert "reproduce: shadergen stress --technique hair_ward --cases 0 --target glsl " \
           "--seed 3" in res.output


@pytest.mark.parametrize("technique,old,new", [
    ("hair_ward", "12.566370614359172", "12.62"),            # 4 pi off by 0.4 %
    ("skin_cook_torrance", "3.141592653589793", "3.15")])   # pi off by 0.3 %
def test_backward_error_judging_still_catches_a_wrong_constant(technique, old, new):
    """Where a technique is judged by backward error ([stress] backward), a formula error of
    a few tenths of a percent is still far outside the interval."""
    from shadergen.stress.domain import domain_of
    assert domain_of(techniques()[technique]).backward
    edit = _Replace(re.escape(old), new)
    r = _stress(technique, {}, edit)
    assert edit.hits and not r.ok
    assert any(f.why == "error" and "~" not in f.check for f in r.failures)


@pytest.mark.parametrize("target", ["glsl", "glsl_es", "opencl"])
def test_exact_filter_of_a_far_off_uv_is_the_edge_texel(target):
    """Regression (#16, found by the stress in water_surface: eye 5 km away, focal 51): a uv
    so far off that uv * size overflows int must still clamp to the nearer edge (the index
    conversion gave INT_MIN: the opposite edge)."""
    import numpy as np
    from shadergen.render import render_source
    from shadergen.runners.base import EXACT_FILTERING, RunRequest
    t = targets()[target]
    runner = require_runner(t.runner)
    tex = np.zeros((4, 8, 4), np.float32)
    tex[..., 0] = np.arange(8, dtype=np.float32)         # x index in r
    tex[..., 1] = np.arange(4, dtype=np.float32)[:, None]  # y index in g
    body = ("vec4 a = sample_linear(tex, vec2(3.0e9, -3.0e9));\n"
            "vec4 b = sample_linear(tex, vec2(-3.0e9, 3.0e9));\n"
            "sg_out_r = vec4(a.x, a.y, b.x, b.y);")
    src = render_source(t, body, "sg_test", textures=["tex"], outputs=["r"])
    req = RunRequest(src, "sg_test", (2, 2), {"tex": tex}, {"tex": "linear"}, outputs=["r"],
                     options=list(t.options.get("build_options", [])), stage=t.stage,
                     defines=[EXACT_FILTERING])
    out = runner.run(req)["r"]
    np.testing.assert_array_equal(out[0, 0], [7.0, 0.0, 0.0, 3.0])


def test_a_value_outside_the_declared_output_range_fails_within_tolerance():
    """[stress] range: a value inside the tolerance of the reference but outside the
    output's declared range (a negative radiance) is a failure of its own."""
    import numpy as np
    from shadergen.stress.engine import _judge
    t = techniques()["skin_oily_blinn_phong"]
    want = np.zeros((2, 2, 4))
    got = want.copy()
    got[1, 0, 2] = -1e-6                         # within 1e-5 of the reference, but < 0
    args = (t, "w", "base", {}, "glsl", "specular", got, want, 1e-5, 4, [], {
        n: np.zeros((2, 2, 4)) for n in t.inputs}, 0)
    f, _ = _judge(*args, lo_hi=(0.0, float("inf")))
    assert f is not None and f.why == "out of range" and f.pixel == (0, 1) and f.channel == 2
    assert _judge(*args)[0] is None              # without the range it passes


def _strategy(p):
    """A hypothesis strategy over a parameter's declared range (the stress rounds the values
    to float32, as a uniform carries them)."""
    from hypothesis import strategies as st
    from shadergen.catalog import PARAM_COMPONENTS
    lo, hi = p.range
    one = st.floats(lo, hi, allow_nan=False)
    n = PARAM_COMPONENTS[p.type]
    return one if n == 1 else st.lists(one, min_size=n, max_size=n)


# Findings of this property, fixed, each a declared [stress] case of its technique (run by
# test_fixed_degenerate_inputs_pass): skin_oily_blinn_phong with light and camera at one point,
# the normal at the half vector and big_lobe 2048 (1.07e-5 against 1e-5; the lobes from 1 - N.H).
@pytest.mark.parametrize("technique", ["hair_ward", "skin_cook_torrance", "shadow_dp_pcf",
                                       "skin_oily_blinn_phong"])
def test_property_every_uniform_value_in_range_passes_the_stress(technique):
    """Property (hypothesis): any uniform parameter values over the declared ranges, as the
    base of a stress run (planted cases, constants' range ends), pass on every backend."""
    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st
    t = techniques()[technique]
    uniforms = {n: _strategy(p) for n, p in t.params.items() if p.uniform and p.range}
    for name in sorted(targets()):
        if targets()[name].emits(technique):
            require_runner(targets()[name].runner)

    @settings(max_examples=4, deadline=None, derandomize=True,
              suppress_health_check=[HealthCheck.too_slow])
    @given(st.fixed_dictionaries(uniforms))
    def check(drawn):
        r = _stress(technique, drawn)
        assert r.ok, [(f.set_label, f.check, f.why, f.case, f.error) for f in r.failures[:3]]
    check()


def test_a_vertex_stage_technique_is_stressed_as_its_stage():
    """Regression: a vertex-stage technique (water_gerstner_mesh, geometry passes) ran as a
    fragment program (`gl_Position` undeclared: a compile failure per set); it runs as the
    stage validation runs it."""
    r = _stress("water_gerstner_mesh", {})
    assert r.ok, [(f.set_label, f.check, f.why) for f in r.failures[:3]]
    assert r.values > 0 and all(n == 0 for n in r.nonfinite.values())
