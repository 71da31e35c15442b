"""The target layer's data and generation rules: folders and their inheritance, literal
spelling, completeness over the catalogue, dialect-only templates. A target's own rules
(its reserved words checked against the real compiler, its literal and constructor
rewrites) are tested in its folder, targets/<t>/."""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from shadergen import parity
from shadergen.catalog import techniques, tomllib
from shadergen.render import render_variant, technique_text
from shadergen.runners import runner_paths
from shadergen.strict import catalog_variants
from shadergen.target import format_float, targets
from shadergen.testing import every_target

TECHS = sorted(techniques())


@pytest.mark.parametrize("target", every_target())
def test_every_target_folder_declares_what_the_layer_needs(target):
    t = targets()[target]
    assert t.prelude_path.is_file() and t.entry_path.is_file(), t.name
    assert t.options["precision_spec"] in parity.specs(), t.name
    assert t.module("strict") and t.runner in runner_paths(), t.name
    assert set(t.types) >= {"float", "int", "bool", "vec2", "vec3", "vec4", "color"}
    for stage in t.stages:
        assert t.entry_path_for(stage).is_file(), (t.name, stage)
    with pytest.raises(KeyError):
        t.entry_path_for("no_such_stage")
    words = t.options["reserved"]
    assert len(words) == len(set(words)) and all(re.fullmatch(r"\w+", w) for w in words)
    for p in t.options.get("reserved_patterns", []):
        assert set(p) == {"regex", "why"} and re.compile(p["regex"]) and p["why"]


def test_pack_file_names_do_not_collide_between_targets():
    exts = [t.file_ext for t in targets().values()]
    assert len(exts) == len(set(exts))


@pytest.mark.parametrize("target", [n for n, t in sorted(targets().items()) if t.inherit])
def test_a_derived_target_holds_only_what_differs_from_its_parent(target):
    """A file of the child's folder that is byte-identical to its parent's would be a copy
    the inheritance makes unnecessary; and the declaration repeats no parent value."""
    t = targets()[target]
    parent = targets()[t.inherit]
    assert t.lineage[1:] == parent.lineage
    for f in t.folder.iterdir():
        if f.is_file() and f.suffix in (".j2", ".py") and not f.name.startswith("test_"):
            there = parent.file(f.name)
            assert not there.is_file() or there.read_bytes() != f.read_bytes(), f.name
    declared = tomllib.loads((t.folder / "target.toml").read_text(encoding="utf-8"))
    for key, value in declared.items():
        if key not in ("name", "inherit"):
            inherited = parent.options.get(key, getattr(parent, key, None))
            assert value != inherited, f"{target}: {key} repeats {t.inherit}'s value"


def _write_target(root, name, **keys):
    body = "".join(f"{k} = {v}\n" for k, v in keys.items() if not k.startswith("_"))
    body += keys.get("_tables", "")
    (root / name).mkdir()
    (root / name / "target.toml").write_text(f'name = "{name}"\n' + body, encoding="utf-8")
    return root / name


def test_inherit_merges_tables_key_by_key_replaces_lists_and_adds_reserved(tmp_path,
                                                                            monkeypatch):
    base = _write_target(tmp_path, "base", language='"B"', stage='"frag"', file_ext='"b"',
                         runner='"base"', array_init='"{values}"', reserved='["one", "two"]',
                         build_options='["-a", "-b"]',
                         _tables='[types]\nfloat = "float"\nint = "int"\n'
                                 '[glslang]\nfrag = ["-S", "frag"]\n')
    (base / "prelude.j2").write_text("p")
    (base / "entry.j2").write_text("e")
    kid = _write_target(tmp_path, "kid", inherit='"base"', language='"K"', file_ext='"k"',
                        reserved='["three", "one"]', build_options='["-c"]',
                        _tables='[types]\nint = "long"\n')
    (kid / "entry.j2").write_text("kid's")
    monkeypatch.setattr("shadergen.target.targets_root", lambda: tmp_path)
    targets.cache_clear()
    try:
        found = targets()
    finally:
        targets.cache_clear()
    k = found["kid"]
    assert (k.language, k.stage, k.file_ext, k.runner, k.inherit) == ("K", "frag", "k", "base",
                                                                       "base")
    assert k.types == {"float": "float", "int": "long"}                # merged key by key
    assert k.options["build_options"] == ["-c"]                        # lists replaced
    assert k.options["reserved"] == ["one", "two", "three"]            # ... reserved adds up
    assert k.options["glslang"] == {"frag": ["-S", "frag"]}
    assert k.prelude_path == base / "prelude.j2" and k.entry_path == kid / "entry.j2"
    assert k.lineage == (kid, base) and found["base"].lineage == (base,)
    assert found["base"].options["reserved"] == ["one", "two"]


def test_an_inheritance_cycle_or_an_unknown_parent_is_refused(tmp_path, monkeypatch):
    common = dict(language='"L"', stage='"frag"', file_ext='"x"', runner='"r"',
                  _tables='[types]\nfloat = "float"\n')
    _write_target(tmp_path, "a", inherit='"b"', **common)
    _write_target(tmp_path, "b", inherit='"a"', **common)
    monkeypatch.setattr("shadergen.target.targets_root", lambda: tmp_path)
    targets.cache_clear()
    try:
        with pytest.raises(ValueError, match="cycle"):
            targets()
        (tmp_path / "b" / "target.toml").write_text(
            (tmp_path / "b" / "target.toml").read_text().replace('"a"', '"nowhere"'))
        with pytest.raises(ValueError, match="inherits 'nowhere'"):
            targets()
    finally:
        targets.cache_clear()


@pytest.mark.parametrize("x", [0.0, -0.0, 1.0, 0.1, 1e-7, 3e20, 16777216.0, 1 / 3, -2.5e-38])
def test_format_float_round_trips_through_float32_and_stays_a_float(x):
    s = format_float(x)
    assert "." in s or "e" in s
    assert np.float32(float(s)) == np.float32(x) and str(np.float32(float(s))) == str(np.float32(x))


@pytest.mark.parametrize("tech", TECHS)
def test_every_technique_renders_for_every_target(tech):
    """The cheap completeness check (MaterialX's): each declared technique has an
    implementation for every target, folded and with uniforms -- every target that emits it:
    one without a `techniques` list in its target.toml emits every technique."""
    variants = catalog_variants(techniques()[tech])
    assert {v.target.name for v in variants} == {n for n, t in targets().items()
                                                 if t.emits(tech)}
    stage = techniques()[tech].stage       # a vertex program: where a vertex entry exists
    assert {n for n, t in targets().items() if "techniques" not in t.options and
            (stage != "vert" or "vert" in t.stages)} <= {v.target.name for v in variants}
    for v in variants:
        src = render_variant(v)
        assert v.entry in src or v.target.stage != "kernel"      # GLSL's entry is main()
        for o in v.technique.outputs:
            assert f"sg_out_{o}" in src


_COMMENT = re.compile(r"//[^\n]*|/\*.*?\*/", re.S)
_CALL = re.compile(r"\b([A-Za-z_]\w*)\s*\(")
_DEFINED = re.compile(r"\b(?:void|bool|int|float|[bi]?vec[234])\s+([A-Za-z_]\w*)\s*\(")
LANGUAGE = {"if", "for", "while", "return", "switch", "bool", "int", "float", "vec2", "vec3",
            "vec4", "ivec2", "ivec3", "ivec4"}
DIALECT = {b.name for b in parity.BUILTINS} | set(parity.NON_NUMERIC)


def foreign_calls(text: str) -> list[str]:
    """Calls in dialect text that are neither the dialect's, the language's, nor defined in it."""
    text = _COMMENT.sub(" ", text)
    return sorted(set(_CALL.findall(text)) - set(_DEFINED.findall(text)) - LANGUAGE - DIALECT)


def test_the_dialect_scan_flags_target_specific_calls():
    text = ("float f(float x) { return fmod(x, 2.0); }  // texture(t, uv) in a comment\n"
            "vec4 c = texelFetch(t, p, 0) + fetch(t, p) * vec4(f(1.0));")
    assert foreign_calls(text) == ["fmod", "texelFetch"]


@pytest.mark.parametrize("tech", TECHS)
def test_templates_use_only_the_dialect(tech):
    """A call outside the dialect would compile on one target and mean something else (or
    nothing) on another; every dialect builtin is measured by the parity suite."""
    v = catalog_variants(techniques()[tech])[0]
    body, functions = technique_text(v)
    unknown = foreign_calls(functions + "\n" + body)
    assert unknown == [], f"{tech} calls {unknown}: not in the dialect (docs/templates.md)"
    assert "SG_KILL" not in _COMMENT.sub(" ", functions), \
        "SG_KILL in a helper function would only return from the helper on OpenCL"


def test_every_non_numeric_dialect_name_is_executed_by_the_semantics_tests():
    """The parity suite measures the float builtins; the rest of the dialect must each be
    executed on every backend by tests/test_target_semantics.py."""
    text = (Path(__file__).parent / "test_target_semantics.py").read_text(encoding="utf-8")
    missing = [n for n in parity.NON_NUMERIC if not re.search(rf"\b{n}\(", text)]
    assert missing == []
