"""The pictures of docs/techniques.md for the techniques added with issue #18 (float64
references on the default validation inputs, 256x256, panels side by side, the report's
display mapping): python benchmarks/doc_pictures.py [--size 256] -> docs/img/<name>.png"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from shadergen import api
from shadergen.report import Display, write_png
from shadergen.tables.skin import TSD_PASSES
from shadergen.tables.water_fft import FFT_PASSES, FFT_SIZE

IMG = Path(__file__).resolve().parents[1] / "docs" / "img"


def _panel(img: np.ndarray, ref: np.ndarray | None = None, channels: int = 3) -> np.ndarray:
    d = Display(img if ref is None else ref, channels)
    return np.asarray(d(img))[::-1]                       # row 0 is the bottom


def _save(name: str, panels: list[np.ndarray]) -> None:
    h = max(p.shape[0] for p in panels)
    gap = np.full((h, 4, 3), 255, np.uint8)
    row = []
    for p in panels:
        row += [p, gap]
    write_png(IMG / f"{name}.png", np.concatenate(row[:-1], 1))
    print("wrote", IMG / f"{name}.png")


def _tsd_chain(size):
    inp = api.default_inputs("skin_tsd_irradiance", size)
    irr = api.run_reference("skin_tsd_irradiance", inp)["irradiance"]
    st = api.default_inputs("skin_tsd_blur", size)["stretch"]
    passes, src = [], irr
    for _ in range(TSD_PASSES):
        src = api.run_reference("skin_tsd_blur", {"source": src, "stretch": st})["blurred"]
        passes.append(src)
    return irr, passes


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--size", type=int, default=256)
    size = (ap.parse_args(argv).size,) * 2
    inp = api.default_inputs("skin_sss_premask", size)
    _save("skin_sss_premask", [_panel(inp["light"]),
                               _panel(api.run_reference("skin_sss_premask", inp)["masked"])])
    irr, passes = _tsd_chain(size)
    _save("skin_tsd_irradiance", [_panel(api.default_inputs("skin_tsd_irradiance", size)
                                         ["texture_normal"][..., :3]), _panel(irr)])
    _save("skin_tsd_blur", [_panel(irr), _panel(passes[5], irr), _panel(passes[11], irr)])
    c = api.default_inputs("skin_tsd_combine", size)
    gauss = {f"gauss{g}": passes[2 * g + 1] for g in range(6)}
    out = api.run_reference("skin_tsd_combine", {"uv": c["uv"]} | gauss)["diffused"]
    flat = api.run_reference("skin_tsd_combine", {"uv": c["uv"]} |
                             {f"gauss{g}": irr for g in range(6)})["diffused"]
    _save("skin_tsd_combine", [_panel(flat), _panel(out, flat),
                               _panel(8 * np.abs(out - flat), flat)])
    j = api.default_inputs("jitter_alt_texel", size)
    _save("jitter_alt_texel", [_panel(j["light"]), _panel(api.run_reference(
        "jitter_alt_texel", j, {"spacing": 2})["blurred"], j["light"])])
    h = api.default_inputs("hair_ward_selected", size)
    sel = api.run_reference("hair_light_select", {"lights": h["lights"], "normal": h["normal"]})
    given = api.run_reference("hair_ward_pass", {k: h[k] for k in (
        "back_buffer", "normal", "position", "tangent")})["color"]
    chosen = api.run_reference("hair_ward_selected", h)["color"]
    _save("hair_light_select", [_panel(sel["selection"][..., :1].repeat(3, -1) / 7.0)])
    _save("hair_ward_selected", [_panel(given), _panel(chosen, given)])
    water_normals(size)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())


def water_normals(size) -> None:
    """Slide 84's normal sources: the blended moving maps and the FFT ocean, each with the
    water pass shaded by it."""
    inp = api.default_inputs("water_normal_blend", size)
    blend = api.run_reference("water_normal_blend", inp)["normal"]
    surf = api.default_inputs("water_surface", size)
    shaded = api.run_reference("water_surface", surf | {"normal": blend})["color"]
    unit = np.array([-1.0, 1.0])                          # normals shown as 0.5 + 0.5 n
    _save("water_normal_blend", [_panel(inp["normal"], unit), _panel(blend, unit),
                                 _panel(shaded)])

    # the FFT ocean: spectrum, the 12 butterfly passes, the normal pass, the water pass
    sp = api.run_reference("water_fft_spectrum", api.default_inputs("water_fft_spectrum", size))
    field, stage, states = sp["spectrum"], sp["stage"], []
    for _ in range(FFT_PASSES):
        out = api.run_reference("water_fft_butterfly", {"field": field, "stage": stage})
        field, stage = out["result"], out["next_stage"]
        states.append(field)
    n = FFT_SIZE

    def tile(f):                                          # the N x N texels enlarged
        return np.kron(f[:n, :n], np.ones((size[1] // n, size[0] // n, 1)))

    def log_mag(f):                                       # log |c1| of a spectrum, grey
        m = np.log10(np.hypot(f[..., 0], f[..., 1]) + 1e-6)[..., None]
        return ((m - m.min()) / (m.max() - m.min())).repeat(3, -1)

    # the spectrum with the zero frequency moved to the centre (np.fft.fftshift)
    centred = np.fft.fftshift(sp["spectrum"][:n, :n], axes=(0, 1))
    _save("water_fft_spectrum", [_panel(tile(log_mag(centred)), np.ones(1)),
                                 _panel(tile(sp["spectrum"])[..., :1].repeat(3, -1))])
    rows = [tile(states[k])[..., :1].repeat(3, -1) for k in (2, 5, 11)]
    _save("water_fft_butterfly", [_panel(r) for r in rows])
    tile = tile(field)
    ocean = api.run_reference("water_fft_normal", api.default_inputs("water_fft_normal", size)
                              | {"field": field})["normal"]
    shaded = api.run_reference("water_surface", surf | {"normal": ocean})["color"]
    _save("water_fft_ocean", [_panel(tile[..., :1].repeat(3, -1)), _panel(ocean, unit),
                              _panel(shaded)])
