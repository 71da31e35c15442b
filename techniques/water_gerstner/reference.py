"""water_gerstner's reference (Drobot, seed slides 78-111): Gerstner wave geometry.

Written from the formulas of the sources (numpy float64), never from the templates:
- Gerstner waves: GPU Gems 1 ch. 1 (M. Finch, "Effective Water Simulation from Physical
  Models", 2004), eq. 8-9 and 12, with the 2 pi factors the printed copies lost
  (../shared/TECHNIQUES.md s7): for wave i with amplitude A_i, wavelength L_i, speed s_i and
  unit direction D_i = (cos a_i, sin a_i), w_i = 2 pi / L_i, phi_i = s_i w_i,
  theta_i = w_i D_i.(x, y) + phi_i t, C_i = cos theta_i, S_i = sin theta_i,
  Q_i = q_i / (w_i A_i numWaves) with a steepness q_i per wave (slide 79: waves "differ
  [in] amplitude, frequency, direction, roughness"; Finch's single Q when all are equal) and
      P = (x + sum Q_i A_i D_i.x C_i, y + sum Q_i A_i D_i.y C_i, sum A_i S_i)
      N = (-sum D_i.x w_i A_i C_i, -sum D_i.y w_i A_i C_i, 1 - sum Q_i w_i A_i S_i).
  Shore fade-out (slide 81, "wave amplitude is attenuated with vertex distance to sea
  bottom"): every amplitude is scaled by f = saturate(depth / fade_depth) while Q_i keeps the
  open-water amplitude (otherwise Q_i A_i = Q / (w_i numWaves) would not fade). N treats f
  as locally constant, as Finch's normal does for its per-vertex depth. Eq. 12 is exact for
  one wave and drops the products between waves; the exact normal is cross(dP/dx, dP/dy).
"""
from __future__ import annotations

import numpy as np

from shadergen.reference import normalize, reference, rgba


# -- Gerstner waves ----------------------------------------------------------------------
def gerstner(xy: np.ndarray, depth: np.ndarray, params: dict):
    """(P, N, fade) at rest positions xy (..., 2): P (..., 3); N (..., 3), not normalized:
    Finch's eq. 12, or with params["exact_normal"] the cross product of the analytic
    partial derivatives dP/dx, dP/dy of the summed waves (eq. 10-11)."""
    n = int(params["waves"])

    def f32(name):    # the float32 value the shader receives: at t = 600 s a decimal speed's
        return np.asarray(params[name], np.float32).astype(np.float64)  # rounding moves theta 2e-4 rad
    amp, length = f32("amplitude"), f32("wavelength")
    speed, angle = f32("speed"), f32("direction")
    q, t = f32("steepness"), float(f32("time"))
    f = np.clip(depth / params["fade_depth"], 0.0, 1.0)
    shape = xy.shape[:-1] + (3,)
    p, nrm = np.zeros(shape), np.zeros(shape)
    bx, ty = np.zeros(shape), np.zeros(shape)
    p[..., :2] = xy
    nrm[..., 2], bx[..., 0], ty[..., 1] = 1.0, 1.0, 1.0
    for i in range(n):
        w = 2.0 * np.pi / length[i]
        phi = speed[i] * w
        d = np.array([np.cos(angle[i]), np.sin(angle[i])])
        theta = w * (xy @ d) + phi * t
        c, s = np.cos(theta), np.sin(theta)
        qi = q[i] / (w * amp[i] * n)
        a = f * amp[i]                                   # the faded amplitude
        p[..., 0] += qi * a * d[0] * c
        p[..., 1] += qi * a * d[1] * c
        p[..., 2] += a * s
        nrm[..., 0] -= d[0] * w * a * c
        nrm[..., 1] -= d[1] * w * a * c
        nrm[..., 2] -= qi * w * a * s
        for grad, k in ((bx, 0), (ty, 1)):               # d/dx (k = 0), d/dy (k = 1)
            grad[..., 0] -= qi * w * a * d[0] * d[k] * s
            grad[..., 1] -= qi * w * a * d[1] * d[k] * s
            grad[..., 2] += w * a * d[k] * c
    if params.get("exact_normal", False):
        nrm = np.cross(bx, ty)
    return p, nrm, f


@reference("water_gerstner")
def water_gerstner(inputs: dict, params: dict) -> dict:
    g = inputs["grid"].astype(np.float64)
    p, nrm, f = gerstner(g[..., :2], g[..., 2], params)
    n = normalize(nrm)
    return {"position": np.concatenate([p, f[..., None]], -1), "normal": rgba(n)}
