"""The plan: only what the scene needs, and scene passes once however many materials read them."""
from __future__ import annotations

from shadergen.dsl import check_source
from shadergen.plan import SCENE_PASS, make_plan

GLOSSY = """
material chrome : glass { reflection = reflection_spheremap(roughness: 0.2) }
material window : glass { transparency = glass_fresnel(ior: 1.5) }
material frosted : translucent { transparency = translucency_lerp(translucency: 1.0) }
scene s { use chrome, window, frosted  targets glsl, opencl }
"""


def plan_of(text: str, only=None):
    return make_plan(check_source(text, "t.sg").scenes[0], only)


def test_required_pass_is_planned_once_per_target_for_all_its_readers():
    plan = plan_of(GLOSSY)
    shared = [v for v in plan.variants if v.technique.name == "pyramid_downsample"]
    assert sorted(v.target.name for v in shared) == ["glsl", "opencl"]
    assert {v.material for v in shared} == {SCENE_PASS}
    assert len({v.file for v in shared}) == 2      # one program per target
    assert all(v.file.startswith("pyramid_downsample/") for v in shared)


def test_a_material_that_already_builds_the_pass_serves_it():
    text = GLOSSY.replace("scene s { use chrome,", "scene s { use pyr, chrome,") + \
        "material pyr : translucent { pyramid = pyramid_downsample(tent: true) }\n"
    plan = plan_of(text)
    shared = [v for v in plan.variants if v.technique.name == "pyramid_downsample"]
    assert [v.material for v in shared] == ["pyr", "pyr"]


def test_nothing_outside_the_scene_is_planned():
    text = "material face : skin { specular = skin_oily_blinn_phong() }\n" \
           "material unused : glass { transparency = glass_fresnel() }\n" \
           "scene s { use face  targets opencl }\n"
    plan = plan_of(text)
    assert plan.techniques == ["skin_oily_blinn_phong"]
    assert [v.target.name for v in plan.variants] == ["opencl"]
    assert plan_of(GLOSSY, ["glsl"]).variants and \
        all(v.target.name == "glsl" for v in plan_of(GLOSSY, ["glsl"]).variants)


def test_the_plan_prints_as_data():
    j = plan_of(GLOSSY).to_json()
    assert j["techniques"] == sorted(["glass_fresnel", "pyramid_downsample",
                                      "reflection_spheremap", "translucency_lerp"])
    assert all({"material", "technique", "target", "file", "constants", "uniforms"} <= set(v)
               for v in j["variants"])


def test_the_showcase_uses_every_technique_of_the_catalogue():
    from shadergen.testing import EXAMPLES
    from shadergen.catalog import techniques
    from shadergen.dsl import check_file
    plan = make_plan(check_file(EXAMPLES / "showcase.sg").scene("showcase"))
    assert set(plan.techniques) == set(techniques())


def test_docs_catalogue_is_the_current_one_and_every_technique_has_a_section():
    from shadergen.testing import ROOT
    from shadergen.catalog import techniques
    from shadergen.cli import catalogue_markdown
    doc = ROOT / "docs/techniques.md"
    text = doc.read_text()
    assert catalogue_markdown() in text          # regenerate: shadergen list --markdown
    for name, t in techniques().items():
        assert f"### {name}" in text, name
        section = text.split(f"### {name}", 1)[1].split("\n### ", 1)[0]
        for p in t.params:                        # every parameter is explained
            assert f"`{p}`" in section, (name, p)
        assert "](img/" in section, name          # with a picture that exists
        img = section.split("](img/", 1)[1].split(")", 1)[0]
        assert (doc.parent / "img" / img).is_file(), img


def test_parameters_without_a_source_spelling_fail_only_when_the_source_uses_them():
    import dataclasses

    import pytest

    from shadergen.catalog import Param, techniques
    from shadergen.errors import ShadergenError
    from shadergen.ir import ParamValue
    from shadergen.plan import Variant
    from shadergen.render import render_variant
    from shadergen.target import targets
    t = techniques()["skin_oily_blinn_phong"]
    mode = Param("mode", "enum(fast, exact)", "fast")
    t2 = dataclasses.replace(t, params={**t.params, "mode": mode})
    params = {n: ParamValue(n, p.type, p.default) for n, p in t2.params.items()}
    v = Variant("m", t.slot, t2, targets()["opencl"], params)
    assert "0.028f" in render_variant(v)           # the template never spells `mode`: fine
    with pytest.raises(ValueError, match="cannot be folded"):
        targets()["opencl"].literal("fast", "enum(fast, exact)")
    broken = dataclasses.replace(v, params={**params, "f0": ParamValue("f0", "list<float>", [1])})
    with pytest.raises(ShadergenError) as e:
        render_variant(broken)
    assert e.value.diagnostics[0].code == "E-render"


def test_required_scene_passes_can_be_planned_with_their_defaults():
    from shadergen.catalog import techniques
    cat = techniques()
    for t in cat.values():
        for r in t.requires:
            assert r in cat, (t.name, r)
            assert all(p.default is not None for p in cat[r].params.values()), r
