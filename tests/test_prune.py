"""Prelude pruning (shadergen/prune.py): entries nothing uses are left out, by tokens and
transitively; what a program uses is kept, comments with it."""
from __future__ import annotations

from shadergen.dsl import check_file
from shadergen.plan import make_plan
from shadergen.prune import entries, prune
from shadergen.render import render_variant
from shadergen.testing import EXAMPLES

PRELUDE = """// header line
// second header line
typedef float2 vec2;
// comment of helper
#define helper(x) ((x) + base(x))
#define base(x) (x)
#define unused_macro(x) (x) * 2 \\
    + 1
int idiv(int a, int b) { return a / b; }
float3 refract(float3 i, float3 n, float eta)
{
    float k = 1.0f - eta;
    return k < 0.0f ? (float3)(0.0f) : eta * i;
}
#ifdef SG_EXACT_FILTERING
float4 sg_sample_exact(int tex) { return helper(tex); }
#define sample_linear(tex, uv) sg_sample_exact((tex))
#else
#define sample_linear(tex, uv) read_imagef((tex), (uv))
#endif
#pragma kept_because_unrecognised
"""


def test_entries_put_the_prelude_back_together():
    assert "\n".join(line for e in entries(PRELUDE) for line in e.lines) == PRELUDE


def test_only_what_the_program_uses_is_kept_transitively_by_tokens():
    out = prune(PRELUDE, "void main() { vec2 p; float y = helper(1) + my_idiv_2(3); }")
    assert "#define helper" in out and "#define base" in out      # helper -> base
    assert "// comment of helper" in out and "// header line" in out
    assert "typedef float2 vec2;" in out and "#pragma kept_because_unrecognised" in out
    for gone in ("unused_macro", "+ 1", "int idiv", "refract", "float k", "SG_EXACT",
                 "sample_linear"):
        assert gone not in out, gone               # my_idiv_2 is not a use of idiv
    out = prune(PRELUDE, "x = sample_linear(t, uv);")             # the group, whole
    assert "#ifdef SG_EXACT_FILTERING" in out and "#endif" in out and "read_imagef" in out
    assert "#define helper" in out              # used inside the kept group


def _sources(example: str) -> dict[tuple[str, str], str]:
    plan = make_plan(check_file(str(EXAMPLES / example)).scene(None))
    return {(v.material, v.target.name): render_variant(v) for v in plan.variants}


def test_a_program_carries_the_filter_helpers_only_when_it_filters():
    for (_, target), src in _sources("skin.sg").items():        # fetches only
        if target != "cpp":
            assert "int idiv(" not in src and "sg_sample_exact" not in src, target
    users = [src for src in _sources("glass.sg").values() if "sample_linear(" in src]
    assert users and all("sg_sample_exact" in src for src in users)
