"""The Pareto front of (time, error) points: those no other point beats on both."""
from __future__ import annotations


def front(points: list[tuple[float, float]]) -> list[bool]:
    """For each (time, error), whether it is on the front: no other point is at least as fast
    and at least as accurate, and strictly better in one."""
    def beaten(i: int) -> bool:
        t, e = points[i]
        return any(t2 <= t and e2 <= e and (t2 < t or e2 < e)
                   for j, (t2, e2) in enumerate(points) if j != i)
    return [not beaten(i) for i in range(len(points))]
