"""The 2x2 layer patterns of semi-transparent surfaces in the deferred path (slide 34),
declared once for the references, the input generators, the benchmarks and the templates
(`tables.semi_layer_owners`, read by techniques/_lib/semi_patterns.j2).
"""
from __future__ import annotations

from . import table

# Quad position q = (x & 1) + 2 * (y & 1) -> owning layer (0 = solid, 1..3 transparent, back to
# front). Slide 34 draws the quads "O T1 / T1 O", "O T2 / T1 O", "T3 O / T1 T2"; 75:25 gives
# the solid three positions.
LAYER_PATTERNS = {
    0: ("2 layers 75:25", (0, 0, 0, 1)),
    1: ("2 layers 50:50 (checkerboard)", (0, 1, 1, 0)),
    2: ("3 layers 50:25:25", (0, 2, 1, 0)),
    3: ("4 layers 25:25:25:25", (3, 0, 1, 2)),
}


@table("semi_layer_owners")
def semi_layer_owners() -> dict[int, list[int]]:
    """pattern -> the layer owning each quad position q0..q3 (LAYER_PATTERNS), as ints: the
    templates compare them with layer indices and spell them with |string."""
    return {pattern: list(owners) for pattern, (_, owners) in LAYER_PATTERNS.items()}
