"""The pictures of docs/techniques.md for the Navier-Stokes splash grid, muddy water and the
reflection blur (issue #17, seed slides 84, 105, 86): the float64 reference chain on a
256x256 grid (the talk's size) over the water scene, from still water, `--steps` frames of
the objects' splashes (shadergen/tables/water_ns.py), each frame advect -> 20 Jacobi
iterations -> project, then the splash normals and the muddy surface pass at 256x256; the
planar reflection blurred and stored as RGBM8 at 512x512 (the talk's size).

    python benchmarks/water_pictures_wns.py [--steps 30]
        -> docs/img/water_ns_*.png, water_muddy.png, water_reflection_blur.png
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from doc_pictures import _save  # noqa: E402  (the same strip of panels, one PNG)

from shadergen import api  # noqa: E402
from shadergen.reference.water_ns import divergence  # noqa: E402
from shadergen.report import Display, heatmap  # noqa: E402
from shadergen.tables.water_ns import NS_JACOBI_ITERATIONS  # noqa: E402

SIZE = (256, 256)


def _panel(img, ref=None, channels=3):
    return np.asarray(Display(img if ref is None else ref, channels)(img))


def simulate(steps: int, size=SIZE):
    """The reference chain from still water: per step the advected state, the Jacobi states
    and the projected field."""
    splats = api.default_inputs("water_ns_advect", size)["splats"]
    field = np.zeros(size[::-1] + (4,))
    for _ in range(steps):
        adv = api.run_reference("water_ns_advect", {"prev": field, "splats": splats})["state"]
        jac, s = [], adv
        for _ in range(NS_JACOBI_ITERATIONS):
            s = api.run_reference("water_ns_jacobi", {"state": s})["state"]
            jac.append(s)
        field = api.run_reference("water_ns_project", {"state": s})["velocity"]
    return adv, jac, field


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=30)
    steps = ap.parse_args(argv).steps
    adv, jac, field = simulate(steps)
    speed = lambda s: np.linalg.norm(s[..., :2], axis=-1, keepdims=True)   # noqa: E731
    _save("water_ns_advect", [_panel(adv[..., :2], channels=2), _panel(speed(adv), channels=1)])
    p = lambda s: s[..., 2:3]                                              # noqa: E731
    _save("water_ns_jacobi", [_panel(p(jac[0]), p(jac[-1]), 1), _panel(p(jac[4]), p(jac[-1]), 1),
                              _panel(p(jac[-1]), channels=1)])
    d0, d1 = divergence(adv)[..., None], divergence(field)[..., None]
    _save("water_ns_project", [_panel(d0, channels=1), _panel(d1, d0, 1),
                               _panel(field[..., :2], adv[..., :2], 2)])
    scene = api.default_inputs("water_ns_normal", SIZE)
    nrm = api.run_reference("water_ns_normal", {"surface": scene["surface"],
                                                "normal": scene["normal"], "velocity": field})
    tilt = lambda n: n[..., [0, 2]]                                        # noqa: E731
    _save("water_ns_normal", [_panel(tilt(scene["normal"]), tilt(nrm["normal"]), 2),
                              _panel(tilt(nrm["normal"]), channels=2),
                              _panel(tilt(nrm["normal"] - scene["normal"]), channels=2)])
    mud = api.default_inputs("water_muddy", SIZE)
    mud["normal"] = nrm["normal"]
    still = dict(mud, velocity=np.zeros_like(field), normal=scene["normal"])
    calm = api.run_reference("water_muddy", still)["color"]
    stirred = api.run_reference("water_muddy", dict(mud, velocity=field))["color"]
    gpu = api.run_technique("water_muddy", dict(mud, velocity=field), backend="opencl")["color"]
    _save("water_muddy", [_panel(calm), _panel(stirred, calm),
                          np.asarray(heatmap(gpu, stirred, 1e-3, 3))])
    hdr = api.default_inputs("water_reflection_blur", (512, 512))["hdr"]
    blurred = api.run_reference("water_reflection_blur", {"hdr": hdr})["hdr"]
    rgbm = api.run_reference("water_rgbm_encode", {"hdr": blurred.astype(np.float16)})["rgbm"]
    stored = api.run_reference("water_rgbm_decode", {"rgbm": np.round(rgbm * 255) / 255})["hdr"]
    crop = lambda a: a[64:224, 256:416]           # noqa: E731  (the shore silhouettes)
    _save("water_reflection_blur", [_panel(crop(hdr)), _panel(crop(blurred), crop(hdr)),
                                    _panel(crop(stored), crop(hdr))])
    print("max speed", float(speed(field).max()), "m/s; max |p|", float(np.abs(field[..., 2]).max()),
          "; divergence left", float(np.abs(d1).sum() / np.abs(d0).sum()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
