"""The checks can fail: for every technique of the catalogue on every target with a runner, a
wrong constant planted in that backend's generated source, or a NaN planted in its output,
makes validation fail -- through validate_pack and through the CLI on a pack on disk.

Parametrized over catalog.techniques() x targets(), so a technique added later is covered
the moment it exists.
"""
from __future__ import annotations

import re

import pytest
from click.testing import CliRunner

from shadergen import binaries
from shadergen.testing import require_runner, technique_target_cases
from shadergen.catalog import techniques
from shadergen.cli import main
from shadergen.ir import ParamValue
from shadergen.pack import Pack, PackEntry, write_pack
from shadergen.plan import Variant
from shadergen.render import render_variant
from shadergen.runners import runner_paths
from shadergen.target import targets
from shadergen.validate import validate_pack

SIZE = (48, 32)          # not square: a swapped x/y shows up
MAX_TRIES = 6            # literals tried, from the end of the source (the technique body)

# A float literal (optionally f-suffixed) not part of an identifier or another number.
_LITERAL = re.compile(
    r"(?<![\w.])((?:\d+\.\d*|\.\d+)(?:[eE][+-]?\d+)?|\d+[eE][+-]?\d+)(f?)(?![\w.])")
_COMMENT_OR_DIRECTIVE = re.compile(r"//[^\n]*|/\*.*?\*/|^[ \t]*#[^\n]*", re.S | re.M)

CASES = technique_target_cases((t, tg) for t in techniques() for tg, target in targets().items()
                               if target.runner in runner_paths())


def _entry(technique: str, target: str, material: str = "m") -> PackEntry:
    """The technique with every parameter at its default, folded into the source."""
    t = techniques()[technique]
    params = {n: ParamValue(n, p.type, p.default, False) for n, p in t.params.items()}
    v = Variant(material, t.slot, t, targets()[target], params)
    return PackEntry(v, render_variant(v))


def literals(source: str) -> list[re.Match]:
    """Float literals of the code (not of comments or preprocessor lines), last first."""
    masked = _COMMENT_OR_DIRECTIVE.sub(lambda m: " " * len(m.group(0)), source)
    return list(_LITERAL.finditer(masked))[::-1]


def perturb(source: str, m: re.Match) -> str:
    """A clearly wrong constant in place of the literal m (x -> 1.5 x + 0.5)."""
    wrong = repr(float(m.group(1)) * 1.5 + 0.5)
    return source[:m.start()] + wrong + m.group(2) + source[m.end():]


def plant_nan(entry: PackEntry) -> str:
    """Every output multiplied by a quiet NaN, plus the NaN, right before it is stored: a
    compiler may fold x * NaN to 0 where x is a constant 0 (Vulkan lets it assume no NaN
    arises, and lavapipe does), not the sum."""
    nan = "as_float(0x7fc00000u)" if entry.variant.target.language.startswith("OpenCL") \
        else "uintBitsToFloat(0x7fc00000u)"
    lines = entry.source.splitlines(keepends=True)
    for o in entry.variant.technique.outputs:
        last = max(i for i, line in enumerate(lines) if f"sg_out_{o}" in line)
        indent = re.match(r"\s*", lines[last]).group(0)
        lines.insert(last, f"{indent}sg_out_{o} = sg_out_{o} * {nan} + {nan};\n")
    return "".join(lines)


def _size(*entries: PackEntry) -> tuple[int, int]:
    """SIZE, or larger where a technique declares a larger min_size (the FFT field)."""
    need = [e.variant.technique.min_size for e in entries]
    return tuple(max([SIZE[i]] + [n[i] for n in need]) for i in (0, 1))


def _validate(*entries: PackEntry):
    return validate_pack(Pack("plant", _size(*entries), list(entries)), _size(*entries))


def _baseline(technique: str, target: str) -> PackEntry:
    require_runner(targets()[target].runner)
    clean = _entry(technique, target)
    report = _validate(clean)
    assert report.ok, f"{technique} does not validate on {target} unplanted: {report.failures}"
    return clean


@pytest.mark.parametrize("technique,target", CASES)
def test_a_wrong_constant_in_one_backend_fails_validation(tmp_path, technique, target):
    clean = _baseline(technique, target)
    tried = []
    for m in literals(clean.source)[:MAX_TRIES]:
        planted = PackEntry(clean.variant, perturb(clean.source, m))
        b = _validate(planted).cases[0].backends[0]
        tried.append(f"{m.group(0)}: {b.status}")
        if b.status == "fail":
            break
    else:
        pytest.fail(f"no planted constant was detected ({'; '.join(tried)})")
    # The same plant, made by hand in a pack on disk, fails the CLI with exit 1 ...
    dest = write_pack(Pack("plant", _size(clean), [clean]), tmp_path / "plant")
    assert CliRunner().invoke(main, ["validate", str(dest)]).exit_code == 0
    (dest / clean.variant.file).write_text(planted.source, encoding="utf-8")
    if binaries.declared(clean.variant.target):     # and its module compiled again, as a
        (dest / binaries.file_for(clean.variant)).write_bytes(planted.compiled())  # build would
    r = CliRunner().invoke(main, ["validate", str(dest)])
    assert r.exit_code == 1, r.output
    assert any(f" {target} " in line and "FAIL" in line for line in r.output.splitlines())


@pytest.mark.parametrize("technique,target", CASES)
def test_a_nan_output_fails_validation(technique, target):
    clean = _baseline(technique, target)
    report = _validate(PackEntry(clean.variant, plant_nan(clean)))
    b = report.cases[0].backends[0]
    assert b.status == "fail" and not report.ok
    for o, m in b.metrics.items():
        assert m.nan > 0 and not m.ok, (o, m)


def test_literals_skip_comments_and_preprocessor_lines():
    src = "#define K 2.0\n// 3.0 here\nfloat a = 1.5f + x1.0 + .25; /* 4.0 */ float b = 1e-3;\n"
    assert [m.group(0) for m in literals(src)] == ["1e-3", ".25", "1.5f"]
    src = "float a = 0.5f + x1.0;"
    assert perturb(src, literals(src)[0]) == "float a = 1.25f + x1.0;"
