"""The Navier-Stokes splash grid's pressure solve and projection (seed slide 84; Stam 1999,
Harris GPU Gems 1 ch. 38): the declared step count, the chain advect -> 20 Jacobi iterations
-> projection on every backend against the chained float64 reference, and what the solve is
for: the projection takes most of the splashes' divergence out. The chain runs in the frame:
examples/frame.sg (`validate --frame`; tests/test_frame*.py)."""
from __future__ import annotations

import numpy as np
import pytest

from shadergen import api
from shadergen.catalog import techniques
from shadergen.reference.water_ns import divergence
from shadergen.tables.water_ns import NS_JACOBI_ITERATIONS
from shadergen.target import targets
from shadergen.testing import require_runner

N = NS_JACOBI_ITERATIONS


def test_the_step_count_is_declared_once_and_read_by_the_projection():
    """20 Jacobi iterations: the technique's repeat, the table the inputs read, and the kind
    the projection reads (the last iteration's) agree."""
    cat = techniques()
    assert N == 20 and cat["water_ns_jacobi"].repeat == N
    assert cat["water_ns_jacobi"].repeat_scale == 1.0
    assert cat["water_ns_project"].inputs["state"].kind == f"water_ns_jacobi{N}"
    assert cat["water_ns_jacobi"].outputs["state"].provides_for(N) == f"water_ns_jacobi{N}"


def _chain(run, size=(40, 32), cold=False):
    """advect -> N Jacobi iterations -> project, each pass fed the one before's output
    (cold: from pressure 0 instead of the warm start)."""
    state = run("water_ns_advect", api.default_inputs("water_ns_advect", size))["state"]
    if cold:
        state = state.copy()
        state[..., 2] = 0.0
    states = [state]
    for _ in range(N):
        state = run("water_ns_jacobi", {"state": state})["state"]
        states.append(state)
    vel = run("water_ns_project", {"state": state})["velocity"]
    return states, vel


def _ref(name, inputs):
    return api.run_reference(name, inputs)


def test_each_iteration_takes_more_divergence_out():
    """The reference chain on a 64x64 grid: the projection after k iterations leaves less of
    the splashes' divergence the larger k (measured L1 share: 0.77 after 5, 0.64 after 10,
    0.49 after 20; 0.36 after 40, 0.11 converged: Jacobi removes short wavelengths first,
    and the half-central divergence never vanishes entirely against the 5-point Laplacian,
    GPU Gems 1 ch. 38's known mismatch), and every iteration lowers the Poisson residual."""
    from shadergen.reference.water_ns import project
    states, vel = _chain(_ref, (64, 64), cold=True)
    div0 = np.abs(divergence(states[0])).sum()
    assert div0 > 1.0
    left = [np.abs(divergence(project(s, s[..., 2]))).sum() / div0 for s in states]
    assert all(b < a for a, b in zip(left, left[1:]))
    assert left[N] < 0.55, left[N]
    assert np.abs(divergence(vel)).sum() / div0 == pytest.approx(left[N], abs=1e-9)
    res = []
    for s in states[1:]:
        p = s[..., 2]
        pad = np.pad(p, 1, mode="edge")
        lap = pad[1:-1, :-2] + pad[1:-1, 2:] + pad[:-2, 1:-1] + pad[2:, 1:-1] - 4 * p
        res.append(np.abs(lap - divergence(s)).sum())
    assert all(b < a for a, b in zip(res, res[1:]))
    assert vel[..., 3].max() == N


def test_the_warm_start_adds_the_iterations_of_successive_steps_up():
    """Frames of the reference chain from still water on a 128x128 grid, each starting its
    Jacobi iterations from the last frame's pressure (water_ns_advect): the divergence the
    projection leaves shrinks frame after frame, well under a cold start's (measured after
    10 frames: 0.27 of the advected field's against 0.51 cold; converged, 0.10)."""
    n = 128
    from shadergen.reference.water_ns import jacobi, project
    splats = api.default_inputs("water_ns_advect", (n, n))["splats"]
    field, left, cold = np.zeros((n, n, 4)), [], []
    for _ in range(10):
        adv = _ref("water_ns_advect", {"prev": field, "splats": splats})["state"]
        s = adv
        for _ in range(N):
            s = _ref("water_ns_jacobi", {"state": s})["state"]
        field = _ref("water_ns_project", {"state": s})["velocity"]
        div0 = np.abs(divergence(adv)).sum()
        left.append(np.abs(divergence(field)).sum() / div0)
        p = np.zeros((n, n))
        for _ in range(N):
            p = jacobi(adv, p)
        cold.append(np.abs(divergence(project(adv, p))).sum() / div0)
    assert left[-1] < 0.6 * left[0], left
    assert left[-1] < 0.6 * cold[-1], (left[-1], cold[-1])


@pytest.mark.parametrize("backend", sorted(targets()))
def test_the_chain_matches_the_chained_reference(backend):
    """Each backend's chain against the reference chain: float32 rounding of each iteration
    (water_ns_jacobi's tolerance, 2e-6) adds at most once per iteration, because an
    iteration's pressure part averages (coefficients 4 x 1/4: it never amplifies an error),
    so the chain stays within (N + 2) x 2e-6 of the reference; the iteration count reaches
    alpha exactly."""
    require_runner(targets()[backend].runner)

    def run(name, inputs):
        return api.run_technique(name, inputs, backend=backend)

    states, vel = _chain(run)
    rstates, rvel = _chain(_ref)
    for k, (s, r) in enumerate(zip(states, rstates)):
        assert np.abs(s - r).max() <= 2e-5 + k * 2e-6, (k, np.abs(s - r).max())
    assert np.abs(vel - rvel).max() <= 2e-5 + (N + 2) * 2e-6
    assert np.all(vel[..., 3] == N)
    assert np.abs(vel[..., :2] - states[0][..., :2]).max() > 1e-2     # it does project


GRID_FRAME = """\
material splash : water {
  ns_advect = water_ns_advect()
  ns_jacobi = water_ns_jacobi()
  ns_project = water_ns_project()
  ns_normal = water_ns_normal()
}
scene grid {
  use splash
  targets glsl
  resolution = (96, 64)
  output normals = splash.ns_normal.normal
}
"""


def _grid_frame(tmp_path):
    from shadergen.dsl.checker import check_file
    from shadergen.frame import build_frame
    f = tmp_path / "grid.sg"
    f.write_text(GRID_FRAME)
    return build_frame(check_file(str(f)).scenes[0])


def test_the_grid_runs_at_256x256_whatever_the_frame_size(tmp_path):
    """The talk's 256x256 (slide 84): the grid's passes, their outputs and the externals they
    read (last step's field, the splash list) are 256x256 in a 96x64 frame; the splash
    normals run at the frame's size and read the grid through texture_size (any_size)."""
    frame = _grid_frame(tmp_path)
    passes = {p.id: p for p in frame.passes}
    grid = [p for p in frame.passes if p.technique.name != "water_ns_normal"]
    assert len(grid) == N + 2
    for p in grid:
        assert p.size == (256, 256) and p.to_json()["size"] == [256, 256]
        for r in list(p.reads.values()) + list(p.writes.values()):
            assert frame.resources[r].size == (256, 256), r
    assert passes["splash.ns_advect"].reads == {"prev": "water_ns_prev@256x256",
                                                "splats": "water_ns_splats@256x256"}
    normal = passes["splash.ns_normal"]
    assert normal.size is None and normal.scale == 1.0
    assert frame.resources[normal.reads["velocity"]].size == (256, 256)
    assert frame.size_multiple == 1            # fixed sizes are no fraction of the frame's


def test_a_read_at_another_fixed_size_is_a_located_error(tmp_path, monkeypatch):
    """A pass reading a fixed-size resource texel for texel (no any_size) runs at its size;
    one that has a fixed size of its own and reads another (here the advection planted at
    128x128 under the 256x256 iterations) is a located E-frame error naming both sizes."""
    import dataclasses

    from shadergen import frame as frame_mod
    from shadergen.errors import ShadergenError
    cat = dict(techniques())
    cat["water_ns_advect"] = dataclasses.replace(cat["water_ns_advect"], frame_size=(128, 128))
    monkeypatch.setattr(frame_mod, "techniques", lambda: cat)
    with pytest.raises(ShadergenError) as e:
        _grid_frame(tmp_path)
    d = e.value.diagnostics[0]
    assert d.code == "E-frame" and d.span is not None and d.span.line == 3   # the ns_jacobi use
    assert "128x128" in d.message and "256x256" in d.message and "any_size" in d.hint
