"""`shadergen bench`: run time against error for every technique (docs/bench.md).

measure.py times a pass alone and the device bandwidth; core.py runs the cases (knob sweeps,
folded vs uniform, the bandwidth bound); pareto.py marks the fronts; tables.py and plot.py
show them; costs are written to shadergen/costs for `auto` knobs (shadergen/quality.py).
"""
from .core import BenchResult, Case, bench, scene_cases, technique_case
from .pareto import front

__all__ = ["BenchResult", "Case", "bench", "front", "scene_cases", "technique_case"]
